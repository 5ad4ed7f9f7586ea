// plot_run.hpp - run one of sins-calib's plot scripts (python3 + matplotlib,
// installed in libexec/ beside the bin/ of sins-calib: sins-allan-plot for --method
// noise, sins-thermal-plot for --method thermal).
#pragma once

// /usr/bin/python3 BINDIR/../libexec/SCRIPT ARG DIR; 0 when it exits 0, else -1 (the script has
// said why on stderr).
int calib_run_plot(const char *script, const char *arg, const char *dir);
