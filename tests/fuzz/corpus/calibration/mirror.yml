%YAML:1.0
---
mirror_normal: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0., 1. ]
mirror_distance: 100.
G: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., -1., 200., 0., 0., 0., 1. ]
mirror_theta: 0.
mirror_phi: 0.
rms_direct: 0.5
rms_mirror: 0.6
iterations: 7
converged: 1
