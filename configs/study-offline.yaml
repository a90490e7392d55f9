# configs/study.yaml with the clips of ../shared/mocap/cmu only, so it renders without a
# network. Rowing and frisbee use LABELLED STAND-INS (the catalog marks them; `render`
# prints the label): 126_03 "Breast Stroke" for rowing, 124_01 "Baseball Pitch" for
# frisbee. Videos of this study are NOT the paper's stimuli.
#
#   rlfd-study validate configs/study-offline.yaml
#   rlfd-study render configs/study-offline.yaml --jobs 2
#   rlfd-study counterbalance configs/study-offline.yaml
#
# Paths are relative to this file; RLFD_MOCAP_DIR is searched before mocap.dir.
name: engagement-rlfd-offline
seed: 20200425
mocap:
  dir: ../../shared/mocap/cmu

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
    clip: "126_03"
    description: STAND-IN for rowing (CMU 126_03 Breast Stroke, not rowing)
    camera_note: "breast stroke on a bench: the face lifts forward to breathe, seen in profile from the staged side view"
    tracked: [lhumerus, rhumerus, lwrist, rwrist, lfemur, rfemur, ltibia, rtibia]
  swimming:
    clip: "126_10"
    description: free style swimming (CMU 126_10)
    camera_note: "face down by the stroke: no view above the floor shows it (breathing turns it under the raised arm); the staged side view shows the stroke, the head and Pepper"
    tracked: [head, lhumerus, rhumerus, lwrist, rwrist, lhand, rhand]
  frisbee:
    clip: "124_01"
    description: STAND-IN for frisbee (CMU 124_01 Baseball Pitch, not frisbee)
    repeat: 3          # the 5.4 s throw, looped seamlessly (render.equal_length makes it 20 s)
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
  # Imitation (Algorithm 2) departures, the paper-literal value under preset: paper:
  # the trunk is imitated against the clip's own mean posture for every skill (world = the
  # paper: a lying performer pins the hips at their limit), and ElbowYaw is held as the elbow
  # straightens (false = the paper). See EngagementConfig in config.py.
  imitation_torso_reference: clip
  # an imitated arm that would pass through Pepper's own body (the guard through its chest
  # tablet) is rolled outward at the shoulder just enough, smoothly (false = the paper)
  imitation_body_clearance: true
  # N mode: the head holds on the face of the first frame (face = it tracks the face)
  n_mode_head: still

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
  dir: ../out/study-offline
  stimuli_base_url: https://example.org/rlfd-study/stimuli/   # where the MP4s will be hosted
# survey: the paper's items are the defaults (see rlfd_study/study/config.py, SurveyConfig)
