# Motion clips for the paper's four skills, from the CMU Graphics Lab Motion Capture
# Database (http://mocap.cs.cmu.edu). The paper names the skills (boxing, rowing,
# swimming, frisbee) and the database, not the trials: 13_17, 79_95, 126_10 and 124_09
# are this project's choice of CMU trials for those skills. Trials and descriptions are CMU's;
# checksums are those of the copies the project was built against. The clips themselves are
# not shipped: download them with `rlfd-study mocap fetch` (see mocap/README.md).
#
# files:  every file by name. sha256: null = not known yet; the first download records
#         it in catalog.lock.yaml (beside the clips for this bundled catalog, beside
#         the catalog for one of your own) and later downloads are checked
#         against it. url: path under base_url; null = not served by mocap.cs.cmu.edu
#         (the BVH files are B. Hahne's "cgspeed" 3dsMax-friendly conversion: a mirror
#         holding them, --base-url, provides them).
# clips:  per trial: the paper skill it serves, CMU's description, the motion file and
#         its ASF skeleton (null for BVH), alternatives tried in order when the first
#         choice is missing, the frame range used (1-based, inclusive; null = whole
#         trial), frame rate, note. primary: this project's chosen trial for the skill. stand_in_for:
#         set on clips that only STAND IN for a skill (offline work); they are labelled
#         as stand-ins everywhere they are used.
attribution: >-
  The data used in this project was obtained from mocap.cs.cmu.edu.
  The database was created with funding from NSF EIA-0196217.
terms: >-
  CMU: "This data is free for use in research projects. You may include this data in
  commercially-sold products, but you may not resell this data directly, even in
  converted form." cgspeed BVH conversion: "free for use in research and commercial
  projects worldwide." Send the citation of published papers to jkh+mocap@cs.cmu.edu.
base_url: http://mocap.cs.cmu.edu/subjects/

files:
  13.asf:     {sha256: eb33390bcbccb739d7622bd583fd9be55020868f68689aa6f2060ad688df10dc, url: 13/13.asf}
  13_17.amc:  {sha256: f024bfe30728fb01debc868c011df16be5d8cca95e8a734dfe00c59722c4cfd1, url: 13/13_17.amc}
  13_18.amc:  {sha256: 46f4cddbc8e7a3585d4e887bec6ccc5dc7e71382ad41e28607ff4ebd9b115cb8, url: 13/13_18.amc}
  124.asf:    {sha256: b0e6a62b7e151200497b8bbcf42d0e95800decabec9254f8653e57dcde45dd45, url: 124/124.asf}
  124_01.amc: {sha256: 7fd098ab1b535c38a3a6ae7c82f7c87299e177ce665dd65fa19db110e22f0857, url: 124/124_01.amc}
  124_09.amc: {sha256: null, url: 124/124_09.amc}
  126.asf:    {sha256: null, url: 126/126.asf}
  126_10.amc: {sha256: null, url: 126/126_10.amc}
  126_03.amc: {sha256: null, url: 126/126_03.amc}
  126_10.bvh: {sha256: af32aefd3bab3eedb8752dbdef9abfc17b3514453c95fde7aad1dac1e7a130e5, url: null}
  126_03.bvh: {sha256: 4a54e5f4d28e0a07ef4d7269f1f6b277591fb3d53ad6c0cf4e4edf2fdfd1210e, url: null}
  79.asf:     {sha256: null, url: 79/79.asf}
  79_95.amc:  {sha256: null, url: 79/79_95.amc}

clips:
  "13_17":
    skill: boxing
    primary: true
    description: boxing
    motion: 13_17.amc
    skeleton: 13.asf
    frames: [1, 4840]
    fps: 120
  "13_18":
    skill: boxing
    description: boxing
    motion: 13_18.amc
    skeleton: 13.asf
    frames: [1, 3000]
    fps: 120
  "126_10":
    skill: swimming
    primary: true
    description: Free Style
    motion: 126_10.bvh
    skeleton: null
    alternatives:
      - {motion: 126_10.amc, skeleton: 126.asf}
    frames: [1, 1253]
    fps: 120
  "124_09":
    skill: frisbee
    primary: true
    description: Frisbee
    motion: 124_09.amc
    skeleton: 124.asf
    frames: null
    fps: 120
  "79_95":
    skill: rowing
    primary: true
    description: rowing
    motion: 79_95.amc
    skeleton: 79.asf
    frames: null
    fps: 120
  "124_01":
    skill: frisbee
    stand_in_for: frisbee
    description: Baseball Pitch
    note: an overhand one-arm throw by the frisbee subject (same skeleton as 124_09); NOT frisbee
    motion: 124_01.amc
    skeleton: 124.asf
    frames: [1, 643]
    fps: 120
  "126_03":
    skill: rowing
    stand_in_for: rowing
    description: Breast Stroke
    note: a cyclic two-arm symmetric pull, only a rough stand-in; NOT rowing
    motion: 126_03.bvh
    skeleton: null
    alternatives:
      - {motion: 126_03.amc, skeleton: 126.asf}
    frames: [1, 2583]
    fps: 120
