// plot_run.cpp - see plot_run.hpp.
#include "plot_run.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern "C" {
#include "sins_tool.h"
}

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

int calib_run_plot(const char *script, const char *arg, const char *dir)
{
    char self[4096];
    const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
    std::string path = script;
    if (len > 0) {
        self[len] = '\0';
        std::string s(self);
        const size_t cut = s.find_last_of('/');
        path = (cut == std::string::npos ? std::string(".") : s.substr(0, cut)) + "/../libexec/" + script;
    }
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        // The provisioned interpreter (SINS_PYTHON, CMakeLists.txt), isolated:
        // whatever python3 is first on PATH, and PYTHONPATH or PYTHONHOME
        // pointing at another interpreter's modules, play no part.
        execl(SINS_PYTHON, "python3", "-I", path.c_str(), arg, dir, static_cast<char *>(nullptr));
        std::fprintf(stderr, "%s: --plot: cannot run %s: %s\n", dir, SINS_PYTHON, std::strerror(errno));
        _exit(127);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    return (WIFEXITED(st) && WEXITSTATUS(st) == 0) ? 0 : -1;
}

void calib_progress(const char *phase, unsigned long long done, unsigned long long total)
{
    sins_tool_progress("sins-calib", phase, done, total);
}

void calib_progress_read(int fd, unsigned long long rows)
{
    if ((rows & 8191u) != 0u) return;
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size <= 0) return;
    const off_t at = lseek(fd, 0, SEEK_CUR);
    if (at >= 0) calib_progress("reading", static_cast<unsigned long long>(at),
                                static_cast<unsigned long long>(st.st_size));
}

void calib_progress_end()
{
    sins_tool_progress_end();
}
