%YAML:1.0
---
image_width: 640
image_height: 4e80
fx: 525.
fy: 525
cx: 319.5
cy: 239.5
distorti@n: [ 0., 0., 0., 5., 0. ]
depth_scale: 5000.
