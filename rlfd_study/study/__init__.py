"""The study: config, stimulus plan, counterbalancing, manifests, rendering jobs."""
