"""What sins-board-emu does before its packages are imported (no Unicorn
needed): --help, --version, and the outputs written to temporaries renamed
on success, removed on an error or a signal (shared INTERFACES.md section 8)."""
import os
import signal
import stat
import sys

USAGE = ("usage: sins-board-emu ELF REC.csv [--cal CAL.json] [--can-in IN.log] --can-out OUT.log\n"
         "                      [--report R.json] [--trace T.txt] [--chip-b-skew-us N]\n"
         "                      [--inject KIND@T[:ARG] ...]\n"
         "  the board image (make firmware: build/cross/bin/sins-fw.elf) on the emulated\n"
         "  STM32F405 board; see docs/board.md\n")


def std_opts(argv):
    """--help: the usage on stdout, --version: the version; then exit 0."""
    for x in argv:
        if x in ("--help", "-h"):
            sys.stdout.write(USAGE)
            sys.exit(0)
        if x == "--version":
            print("sins-board-emu %s" % os.environ.get("SINS_VERSION", "unknown"))
            sys.exit(0)


class Outputs:
    """The run's output files: each written to PATH.tmp.PID, renamed over
    PATH by commit() only when every one was written; abort() (an error, a
    signal) removes the temporaries and leaves every PATH as it was."""

    def __init__(self):
        self.files = []  # [path, tmp, file object or None]
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            if signal.getsignal(sig) != signal.SIG_IGN:
                signal.signal(sig, self._on_signal)

    def _on_signal(self, sig, frame):
        self.abort()
        signal.signal(sig, signal.SIG_DFL)
        os.kill(os.getpid(), sig)

    @staticmethod
    def check(path, inputs):
        """FILE: reason for an output that is a directory or names an input
        (by device and inode), else None."""
        try:
            so = os.stat(path)
        except OSError:
            return None
        if stat.S_ISDIR(so.st_mode):
            return "%s: is a directory" % path
        for p in inputs:
            try:
                si = os.stat(p)
            except (OSError, TypeError):
                continue
            if (si.st_dev, si.st_ino) == (so.st_dev, so.st_ino):
                return "%s: is the input %s: refused (it would be replaced)" % (path, p)
        return None

    def open(self, path):
        """The temporary of PATH, open for text; OSError as 'PATH: reason'."""
        tmp = "%s.tmp.%d" % (path, os.getpid())
        ent = [path, tmp, None]
        self.files.append(ent)
        try:
            ent[2] = open(tmp, "w")
        except OSError as e:
            raise OSError("%s: cannot create: %s" % (path, e.strerror or e)) from e
        return ent[2]

    def commit(self):
        """Close and rename every output; 'PATH: reason' on the first failure
        (then every temporary removed, no PATH touched)."""
        for path, tmp, f in self.files:
            try:
                f.close()
            except OSError as e:
                self.abort()
                return "%s: write error: %s" % (path, e.strerror or e)
        for ent in self.files:
            try:
                os.replace(ent[1], ent[0])
                ent[1] = None
            except OSError as e:
                self.abort()
                return "%s: cannot rename: %s" % (ent[0], e.strerror or e)
        return None

    def abort(self):
        for ent in self.files:
            path, tmp, f = ent
            if f is not None:
                try:
                    f.close()
                except OSError:
                    pass
            if tmp:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
                ent[1] = None
