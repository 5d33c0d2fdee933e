markers:
  - {family: apriltag36h11, id: 1, centre: [0, 1.3, -3.5], normal: [0, 0, 1], up: [0, 1, 0], side_m: 0.15}
  - family: aruco4x4_50
    id: 6
    corners: [[-1.5, 1.675, -1.925], [-1.5, 1.675, -2.075], [-1.5, 1.525, -2.075], [-1.5, 1.525, -1.925]]
