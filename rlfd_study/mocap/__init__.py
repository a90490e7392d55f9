"""Motion capture: readers (ASF/AMC, BVH) -> one motion model (skeleton, rotations, FK)."""
