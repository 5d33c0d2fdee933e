# A simulated study (regard simulate-study, seed 7): groups prefer one kind of product each.
study: supermarket
scene:
  file: ../shelf.glb
  targets: ["product_*"]
participants:
  - id: expert-01
    attributes: {group: expert, age: 25}
    recording: expert-01/gazedata.gz
    format: tobii-g3
    head_poses: expert-01/head_poses.csv
    calibration_targets: expert-01/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: expert-02
    attributes: {group: expert, age: 21}
    recording: expert-02/gazedata.gz
    format: tobii-g3
    head_poses: expert-02/head_poses.csv
    calibration_targets: expert-02/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: expert-03
    attributes: {group: expert, age: 34}
    recording: expert-03/gazedata.gz
    format: tobii-g3
    head_poses: expert-03/head_poses.csv
    calibration_targets: expert-03/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: expert-04
    attributes: {group: expert, age: 20}
    recording: expert-04/gazedata.gz
    format: tobii-g3
    head_poses: expert-04/head_poses.csv
    calibration_targets: expert-04/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: expert-05
    attributes: {group: expert, age: 51}
    recording: expert-05/gazedata.gz
    format: tobii-g3
    head_poses: expert-05/head_poses.csv
    calibration_targets: expert-05/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: expert-06
    attributes: {group: expert, age: 40}
    recording: expert-06/gazedata.gz
    format: tobii-g3
    head_poses: expert-06/head_poses.csv
    calibration_targets: expert-06/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-01
    attributes: {group: novice, age: 35}
    recording: novice-01/gazedata.gz
    format: tobii-g3
    head_poses: novice-01/head_poses.csv
    calibration_targets: novice-01/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-02
    attributes: {group: novice, age: 53}
    recording: novice-02/gazedata.gz
    format: tobii-g3
    head_poses: novice-02/head_poses.csv
    calibration_targets: novice-02/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-03
    attributes: {group: novice, age: 37}
    recording: novice-03/gazedata.gz
    format: tobii-g3
    head_poses: novice-03/head_poses.csv
    calibration_targets: novice-03/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-04
    attributes: {group: novice, age: 37}
    recording: novice-04/gazedata.gz
    format: tobii-g3
    head_poses: novice-04/head_poses.csv
    calibration_targets: novice-04/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-05
    attributes: {group: novice, age: 24}
    recording: novice-05/gazedata.gz
    format: tobii-g3
    head_poses: novice-05/head_poses.csv
    calibration_targets: novice-05/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
  - id: novice-06
    attributes: {group: novice, age: 54}
    recording: novice-06/gazedata.gz
    format: tobii-g3
    head_poses: novice-06/head_poses.csv
    calibration_targets: novice-06/calibration_targets.csv
    analysis_start_s: 11.75   # after the calibration
pipeline:
  fixations: {preset: tobii-glasses}
  gaze: {method: raycast}
  baker: {visibility: exact}
subgroups:
  experts: group == "expert"
  novices: group == "novice"
comparisons:
  - [experts, novices]
statistics: {permutations: 200, seed: 1}
