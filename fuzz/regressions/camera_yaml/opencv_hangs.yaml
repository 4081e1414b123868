---ht: 480
fx: -525.
fy: 525.
cx: 319.5
cy: 239.5
distortion: [ 0., 0., dewth_scale]
depth_scale: 500.
