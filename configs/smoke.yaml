# CI smoke study: the bundled generated motion (demo_wave.bvh), 320x180, 2 s per
# video, all four modes and two delays; renders offline in well under a minute on 2 cores.
#
#   rlfd-study render configs/smoke.yaml --out out/smoke
#   rlfd-study counterbalance configs/smoke.yaml --out out/smoke
#   rlfd-study manifest check out/smoke
name: smoke
seed: 1
mocap:
  dir: ../mocap      # the bundled demo_wave.bvh is found without it
skills:
  wave:
    file: demo_wave.bvh
    description: generated demo motion (arm raises and a wave), not a CMU clip
    stand_in: generated demo motion
    tracked: [head, lhand, rhand, lwrist, rwrist]
render:
  width: 320
  height: 180
  fps: 30
  camera: staged
  crf: 28
  seconds: 2.0
engagement:
  particles: 200
pilot:
  mode: I
  skills: [wave]
  delays: [0.5, 1.0]
  participants: 4      # all 2 orders of 2 delays, twice
main:
  modes: [N, A, I, AI]
  skills: [wave]
  delay: 0.5
  participants: 8      # a 4x4 Williams square, twice
output:
  dir: ../out/smoke
  stimuli_base_url: https://example.org/smoke/
