# Column mapping of the Andersson et al. (2017) hand-labelled benchmark TSV files for regard's
# generic delimited reader (docs/formats.md). SMI Hi-Speed 1250, 500 Hz, monocular (the eye is not
# documented, so the signal is read as the combined one); time = sample index × 2 ms.
name: andersson2017
device: SMI Hi-Speed 1250 (Andersson et al. 2017 benchmark)
delimiter: tab
rate_hz: 500
time: {column: sample, unit: sample}
plane: screen_pixels
eyes:
  combined: {x: x_px, y: y_px, pupil: pupil_col3_vertical_px}
loss: {zero_xy: true}
screen: {width_m: 0.38, height_m: 0.30, width_px: 1024, height_px: 768, distance_m: 0.67}
labels: [label]
