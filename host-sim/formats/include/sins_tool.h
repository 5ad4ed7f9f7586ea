/*
 * sins_tool.h - what every host tool does the same way (shared INTERFACES.md
 * section 8): --help (the usage on stdout, exit 0), --version (the CMake
 * project version, sins_version.h, exit 0), and progress on a terminal (a
 * phase and a percentage on stderr, only when stderr is a tty). Host only.
 */
#ifndef SINS_TOOL_H
#define SINS_TOOL_H
#ifdef __cplusplus
extern "C" {
#endif

/* The project version ("0.1.0"), from CMakeLists.txt's project(). */
const char *sins_tool_version(void);

/* When argv[1..] holds --help or -h (before any "--"): the usage on stdout,
 * 1; --version: "NAME VERSION" on stdout, 1; else 0. The caller exits 0 on 1. */
int sins_tool_std_opts(int argc, char **argv, const char *name, const char *usage);

/* Progress of a phase on a terminal: "\rNAME: PHASE  NN %" on stderr when
 * stderr is a tty and the percentage changed (nothing otherwise);
 * sins_tool_progress_end() ends the line. done <= total. */
void sins_tool_progress(const char *name, const char *phase, unsigned long long done, unsigned long long total);
void sins_tool_progress_end(void);

#ifdef __cplusplus
}
#endif
#endif /* SINS_TOOL_H */
