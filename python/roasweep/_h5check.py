"""Reading HDF5 files that may be damaged: the read runs first in a forked child process.

The HDF5 library checks little of a file's metadata (files of the default format bounds
carry no metadata checksums) and can crash the interpreter on damaged or crafted bytes
(SIGSEGV in its global heap, `malloc(): unaligned tcache chunk` aborts). run_checked(path,
read) runs read() in a child first: if the child dies by a signal, ValueError names the file
and this process never touches it. Otherwise, by default, read() runs here and returns
(raising whatever it raises, as the child saw). With from_child=True the child's own
result (or exception) is returned instead, sent back through a pipe: the file is read once,
and this process never opens it at all; a result that cannot be sent (not picklable) is read
here as by default. The same module serves roasweep.open_results (from_child=True: its
Dataset is loaded into memory) and the plot scripts of outputs/plot (a symbolic link there),
whose readers fill their own objects.

The parent waits on the pipe, which the child's exit closes, so it resumes as soon as the
child is done (no polling delay).
"""
import faulthandler
import gc
import os
import pickle
import select
import signal
import time
import warnings


def _signal_name(sig):
    try:
        return signal.Signals(sig).name
    except ValueError:
        return f"signal {sig}"


def _fork():
    try:  # h5py's global lock, held across fork so that the child never inherits it locked
        from h5py._objects import phil as lock  # by another thread; re-entrant in the child
    except ImportError:
        lock = None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork() of a threaded process
        if lock is not None:
            with lock:
                return os.fork()
        return os.fork()


def _child(read, from_child, w):
    """In the child: read, send (kind, value) when asked, report by the exit status."""
    code = 0
    gc.disable()  # a collection would touch every object, copying the parent's pages
    faulthandler.disable()  # a crash here is reported by the parent, not as a traceback dump
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        try:
            message = ("value", read())
        except Exception as e:  # noqa: BLE001 - sent to the parent to raise there
            message, code = ("raise", e), 1
        if from_child:
            try:
                payload = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - not picklable: the parent reads itself
                payload = pickle.dumps(("reread", None))
            view = memoryview(payload)
            while view:
                view = view[os.write(w, view):]
    except BaseException:  # noqa: B036 - the child reports nothing but its status
        code = 1
    os._exit(code)


def _collect(path, pid, r):
    """The child's bytes and exit status; kills it and raises ValueError past the time limit."""
    try:
        size = os.path.getsize(path)
    except OSError:
        size = 0
    limit = float(os.environ.get("ROASWEEP_READ_TIME_LIMIT_S", 0) or 30.0 + 2.0 * size / 2**20)
    deadline = time.monotonic() + limit
    chunks = []
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                # A child still reading after the limit is stuck in the library (damaged
                # metadata can make it loop): killed, and the file reported (as the CLI does).
                raise ValueError(f"{path}: damaged or not an HDF5 file: reading it did not finish within "
                                 f"{limit:.3g} s (the HDF5 library loops on it; stopped in a checking child "
                                 f"process)")
            try:
                ready, _, _ = select.select([r], [], [], left)
            except InterruptedError:
                continue
            if not ready:
                continue
            chunk = os.read(r, 1 << 20)
            if not chunk:  # the child closed its end: it has exited (or is exiting)
                break
            chunks.append(chunk)
        while True:
            try:
                _, status = os.waitpid(pid, 0)
                return b"".join(chunks), status
            except InterruptedError:
                continue
    except KeyboardInterrupt:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise


def run_checked(path, read, from_child=False):
    """read()'s result after a child process ran it without being killed by a signal: read()
    again here, or (from_child=True) the child's result or exception."""
    if not hasattr(os, "fork"):
        return read()
    r, w = os.pipe()
    try:
        pid = _fork()
    except BaseException:
        os.close(r)
        os.close(w)
        raise
    if pid == 0:
        os.close(r)
        _child(read, from_child, w)
    os.close(w)
    try:
        data, status = _collect(path, pid, r)
    finally:
        os.close(r)
    if os.WIFSIGNALED(status):
        raise ValueError(f"{path}: damaged or not an HDF5 file: the HDF5 library crashed reading it "
                         f"({_signal_name(os.WTERMSIG(status))}, in a checking child process)")
    if from_child and data:
        try:
            kind, value = pickle.loads(data)
        except Exception:  # noqa: BLE001 - e.g. an exception class that does not unpickle
            kind, value = "reread", None
        if kind == "value":
            return value
        if kind == "raise":
            raise value
    return read()
