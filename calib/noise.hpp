// noise.hpp - sins-calib --method noise (calib/noise.cpp, docs/calibration.md
// "Noise characterisation"):
//   sins-calib STILL.csv --method noise [--base CAL.json] -o OUT.json [--plot DIR]
// The overlapping Allan deviation of each sensor of a still recording, the
// fitted white noise N, bias instability B and random walk K per sensor,
// written as the triads' "allan" blocks (and "noise" per sample from N) of
// the base calibration (or the nominal one). Own option parser: sins_calib's
// main hands it the whole command line.
#pragma once

// Exit status: 0, or 2 on bad input or usage (message on stderr).
int noise_main(int argc, char **argv);
