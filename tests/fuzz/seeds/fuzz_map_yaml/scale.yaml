image: a.pgm
resolution: 0.05
mode: scale
negate: 1
