// plot_run.hpp - run one of sins-calib's plot scripts (python3 + matplotlib,
// installed in libexec/ beside the bin/ of sins-calib: sins-allan-plot for --method
// noise, sins-thermal-plot for --method thermal).
#pragma once

// /usr/bin/python3 BINDIR/../libexec/SCRIPT ARG DIR; 0 when it exits 0, else -1 (the script has
// said why on stderr).
int calib_run_plot(const char *script, const char *arg, const char *dir);

// Progress on a terminal (sins_tool.h: a phase and a percentage on stderr,
// only when stderr is a tty): calib_progress(PHASE, DONE, TOTAL); while a
// recording is read, calib_progress_read(FD, ROWS) every 8192 rows (the
// part of the file read); calib_progress_end() ends the line.
void calib_progress(const char *phase, unsigned long long done, unsigned long long total);
void calib_progress_read(int fd, unsigned long long rows);
void calib_progress_end();
