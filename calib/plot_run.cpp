// plot_run.cpp - see plot_run.hpp.
#include "plot_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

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
        execl("/usr/bin/python3", "python3", path.c_str(), arg, dir, static_cast<char *>(nullptr));
        std::fprintf(stderr, "%s: --plot: cannot run /usr/bin/python3: %s\n", dir, std::strerror(errno));
        _exit(127);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    return (WIFEXITED(st) && WEXITSTATUS(st) == 0) ? 0 : -1;
}
