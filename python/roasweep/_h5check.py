"""Reading HDF5 files that may be damaged: the read runs first in a forked child process.

The HDF5 library checks little of a file's metadata (files of the default format bounds
carry no metadata checksums) and can crash the interpreter on damaged or crafted bytes
(SIGSEGV in its global heap, `malloc(): unaligned tcache chunk` aborts). run_checked(path,
read) runs read() in a child first: if the child dies by a signal, ValueError names the file
and this process never touches it; otherwise read() runs here and returns (raising whatever
it raises, as the child saw). The same module serves roasweep.open_results and the plot
scripts of outputs/plot (a symbolic link there).
"""
import os
import signal
import time
import warnings


def _signal_name(sig):
    try:
        return signal.Signals(sig).name
    except ValueError:
        return f"signal {sig}"


def run_checked(path, read):
    """read() after a child process ran it without being killed by a signal."""
    if not hasattr(os, "fork"):
        return read()
    try:  # h5py's global lock, held across fork so that the child never inherits it locked
        from h5py._objects import phil as lock  # by another thread; re-entrant in the child
    except ImportError:
        lock = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork() of a threaded process
        if lock is not None:
            with lock:
                pid = os.fork()
        else:
            pid = os.fork()
    if pid == 0:  # the child: read, report only by its exit status
        code = 0
        try:
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            os.dup2(null, 2)
            read()
        except BaseException:  # noqa: B036 - the child reports nothing but its status
            code = 1
        os._exit(code)
    # A child still reading after the limit is stuck in the library (damaged metadata can
    # make it loop): killed, and the file reported (as the CLI readers do).
    try:
        size = os.path.getsize(path)
    except OSError:
        size = 0
    limit = float(os.environ.get("ROASWEEP_READ_TIME_LIMIT_S", 0) or 30.0 + 2.0 * size / 2**20)
    deadline = time.monotonic() + limit
    delay = 0.0002
    while True:
        try:
            done, status = os.waitpid(pid, os.WNOHANG)
        except InterruptedError:
            continue
        except KeyboardInterrupt:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise
        if done == pid:
            break
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise ValueError(f"{path}: damaged or not an HDF5 file: reading it did not finish within "
                             f"{limit:.3g} s (the HDF5 library loops on it; stopped in a checking child process)")
        time.sleep(delay)
        delay = min(delay * 2, 0.02)
    if os.WIFSIGNALED(status):
        raise ValueError(f"{path}: damaged or not an HDF5 file: the HDF5 library crashed reading it "
                         f"({_signal_name(os.WTERMSIG(status))}, in a checking child process)")
    return read()
