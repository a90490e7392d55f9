# The paper's two studies (Section 4) on the CMU trials of the bundled clip catalog
# (rlfd_study/data/mocap/catalog.yaml; mocap.catalog names another). `rlfd-study init DIR`
# writes this file as DIR/configs/study.yaml; every setting: `rlfd-study config --schema`.
# From the folder that holds configs/ (the repository, or DIR):
#
#   rlfd-study mocap fetch                      # the clips, into mocap/ ($RLFD_MOCAP_DIR when set)
#   rlfd-study validate configs/study.yaml
#   rlfd-study render configs/study.yaml        # as many jobs as the cores and the memory allow
#   rlfd-study counterbalance configs/study.yaml
#
# In the repository without a network: configs/study-offline.yaml (labelled stand-ins for
# rowing 79_95 and frisbee 124_09, which ../shared lacks). Paths are relative to this file;
# RLFD_MOCAP_DIR is searched before mocap.dir.
name: engagement-rlfd
seed: 20200425
mocap:
  dir: ../mocap      # where `rlfd-study mocap fetch` puts the clips

# tracked: the joints Instant attention follows (CMU ASF bone names; a point is the END of
# its bone: lhumerus = elbow, lradius/lwrist = wrist, lhand = hand, lfemur = knee, ltibia = ankle).
# Boxing, frisbee and swimming are taught through the arms: head, elbows, wrists and hands
# (tracking the legs in the free style clip puts ~80 % of the attention on the kicking
# ankles). Rowing drives with the legs and arms together: elbows, wrists, knees and ankles.
skills:
  boxing:
    clip: "13_17"
    description: boxing (CMU 13_17)
    end_s: 20.0
    tracked: [head, lhumerus, rhumerus, lwrist, rwrist, lhand, rhand]
  rowing:
    clip: "79_95"
    description: rowing (CMU 79_95)
    tracked: [lhumerus, rhumerus, lwrist, rwrist, lfemur, rfemur, ltibia, rtibia]
  swimming:
    clip: "126_10"
    description: free style swimming (CMU 126_10)
    camera_note: "face down by the stroke: no view above the floor shows it (breathing turns it under the raised arm); the staged side view shows the stroke, the head and Pepper"
    tracked: [head, lhumerus, rhumerus, lwrist, rwrist, lhand, rhand]
  frisbee:
    clip: "124_09"
    description: frisbee (CMU 124_09)
    tracked: [head, lhumerus, rhumerus, lwrist, rwrist, lhand, rhand]

render:
  width: 1280
  height: 720
  fps: 30            # delays must be whole frames: 0.5 s = 15, 1.0 s = 30, 2.0 s = 60 (the paper's buffers)
  camera: staged     # the paper's fixed staged viewpoint showing both instructor and robot
  crf: 20
  distance_m: 2.0
  seconds: 20.0      # every stimulus lasts 20 s:
  equal_length: true # shorter clips loop seamlessly to 20 s (rlfd-study validate lists each skill's length)

engagement:
  preset: natural    # paper: every deviation from the paper literal at once (docs/DEVIATIONS.md)
  particles: 125     # per filter; the paper leaves M open
  draws: 16          # independent filters per joint, log sigma averaged (1 = Algorithm 1's one filter)
  alpha: 0.02
  sigma_init: 1.0
  length_unit: cm
  # Between Algorithm 1 and Pepper's head: the largest cloud (log sigma averaged over 0.5 s)
  # with hysteresis and a minimum fixation, minimum-jerk gaze shifts and smooth pursuit
  # (every field with its figures: GazeConfig in rlfd_study/study/config.py;
  # benchmarks/bench_gaze.py). `gaze.controller: paper` (part of preset: paper) sends the
  # filter's per-frame argmax straight to the (rate-limited) head: Algorithm 1 literally.
  gaze:
    min_fixation_s: 0.3

# Preliminary study: mode I at three delays, within subject, every order of the delays
# equally often (3! = 6 orders; 30 participants = 5 per order). Boxing: its arm movements
# make the robot's delayed imitation easiest to see.
pilot:
  mode: I
  skills: [boxing]
  delays: [0.5, 1.0, 2.0]
  participants: 30

# Main study: 4 sessions, every mode once and every skill once; Williams square for the
# modes (position and carry-over balanced) with skills balanced over positions and modes:
# blocks of 8 (and of 12) sequences balance any multiple of 4 from 8 up; 48 = 6 blocks of 8.
main:
  modes: [N, A, I, AI]
  skills: [boxing, rowing, swimming, frisbee]
  delay: 1.0
  participants: 48

output:
  dir: ../out/study
  stimuli_base_url: https://example.org/rlfd-study/stimuli/   # where the MP4s will be hosted
# survey: the paper's items are the defaults (see rlfd_study/study/config.py, SurveyConfig)
