"""`dualcarry gripper emulate` as a user runs it from a shell: `emulate &` in an interactive bash with job control
on a real pty, stdin that ends. Real processes, real ptys, the emulator's 10 Hz traffic on. (monitor's endings:
test_gripper_cli.py.)"""

import os
import pty
import re
import select
import signal
import subprocess
import sys
import time

PY = f"{sys.executable} -m dualcarry"


class Shell:
    """An interactive bash (job control on) on the slave side of a pty, driven through the master."""

    def __init__(self, cwd):
        env = {k: v for k, v in os.environ.items() if not k.startswith("DUALCARRY_PORT")}
        env.update(PS1="$ ", TERM="dumb", HOME=str(cwd))
        self.pid, self.fd = pty.fork()
        if self.pid == 0:  # the child: a session leader whose controlling terminal is the pty
            os.chdir(cwd)
            os.execvpe("bash", ["bash", "--norc", "--noprofile", "--noediting", "-i"], env)
        self.out = ""

    def send(self, text):
        os.write(self.fd, text.encode())

    def expect(self, pattern, timeout=30.0):
        """Wait until ``pattern`` appears in the output after what earlier expects consumed; return the match."""
        deadline = time.monotonic() + timeout
        while True:
            m = re.search(pattern, self.out)
            if m:
                self.out = self.out[m.end() :]
                return m
            left = deadline - time.monotonic()
            assert left > 0, f"no {pattern!r} in the shell's output: {self.out!r}"
            ready, _, _ = select.select([self.fd], [], [], left)
            if ready:
                try:
                    self.out += os.read(self.fd, 4096).decode(errors="replace").replace("\r", "")
                except OSError:  # EIO: the shell is gone
                    raise AssertionError(f"the shell exited; output: {self.out!r}") from None

    def close(self):
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(self.pid, 0)
        os.close(self.fd)


def wait_for(path, timeout=30.0):
    deadline = time.monotonic() + timeout
    while not os.path.lexists(path):
        assert time.monotonic() < deadline, f"{path} did not appear"
        time.sleep(0.05)


def test_emulate_in_the_background_of_an_interactive_shell(tmp_path):
    """`emulate &` does not stop itself (tty output or input, terminal modes), `status` from the same shell
    works, the terminal keeps its mode; after `fg` single keys work; Ctrl-Z gives the terminal back; SIGTERM
    ends it cleanly (exit 143, link removed)."""
    sh = Shell(tmp_path)
    try:
        sh.expect(r"\$ ")
        # tostop: a background job that writes to the terminal is stopped unless it sees to it itself
        sh.send(f"stty tostop; {PY} gripper emulate --link port &\n")
        sh.expect(r"\[1\] \d+")
        wait_for(tmp_path / "port")
        sh.send(f"{PY} gripper status --port port --timeout 0.2 --json; echo status-rc=$?\n")
        assert sh.expect(r"status-rc=(\d+)").group(1) == "0"
        sh.send("jobs; stty -a | grep -o -- '-\\?icanon'; echo done-1\n")
        m = sh.expect(r"(\[1\]\+?\s+(\w+).*?)\n(-?icanon)\ndone-1")
        assert m.group(2) == "Running", m.group(1)  # not "Stopped (tty output)" nor "(tty input)"
        assert m.group(3) == "icanon"  # the emulator did not put the shell's terminal in single-key mode
        sh.send("fg\n")
        time.sleep(1.0)  # it is the foreground job now: its next look at the terminal engages single keys
        sh.send("s")  # one key, no Enter
        sh.expect(r"gripper off, joint free")
        sh.send("\x1a")  # Ctrl-Z
        sh.expect(r"Stopped")
        sh.send("stty -a | grep -o -- '-\\?icanon'; bg; echo done-2\n")
        assert sh.expect(r"(-?icanon)\n").group(1) == "icanon"  # the terminal was given back as it was
        sh.expect("done-2")
        sh.send("kill %1; wait %1; echo term-rc=$?\n")
        assert sh.expect(r"term-rc=(\d+)").group(1) == "143"
        assert not os.path.lexists(tmp_path / "port")  # cleaned up on SIGTERM
        assert "Traceback" not in sh.out
    finally:
        sh.close()


_PENDING: dict[int, bytes] = {}  # what read_line read past the line it returned, per pipe


def read_line(fd, timeout=30.0):
    """The next line from a pipe, or AssertionError after ``timeout`` s (never a hung test)."""
    buf = _PENDING.get(fd, b"")
    deadline = time.monotonic() + timeout
    while b"\n" not in buf:
        left = deadline - time.monotonic()
        assert left > 0, f"no line within {timeout} s; got {buf!r}"
        if select.select([fd], [], [], left)[0]:
            chunk = os.read(fd, 4096)
            assert chunk, f"the pipe closed; got {buf!r}"
            buf += chunk
    line, _PENDING[fd] = buf.split(b"\n", 1)
    return line.decode()


def test_emulate_says_when_stdin_ends_and_keeps_running(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "gripper", "emulate"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        port = read_line(proc.stdout.fileno()).strip()
        proc.stdin.write(b"attach")  # the last line without a newline still counts
        proc.stdin.close()
        read_line(proc.stderr.fileno())  # the banner
        assert "object under magnet 1+2" in read_line(proc.stderr.fileno())
        assert "stdin ended" in read_line(proc.stderr.fileno())
        r = subprocess.run(
            [sys.executable, "-m", "dualcarry", "gripper", "on", "--port", port, "--timeout", "0.2"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 0, r.stderr  # still serving
        assert proc.poll() is None
        proc.send_signal(signal.SIGINT)
        assert proc.wait(10) == 130
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_emulate_scripted_through_a_pipe(tmp_path):
    """Lines written in pieces are read to their end; after the pipe ends the emulator still serves."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "dualcarry", "gripper", "emulate"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        port = read_line(proc.stdout.fileno()).strip()
        read_line(proc.stderr.fileno())  # the banner
        for piece in (b"attach 1\ndet", b"ach 1\nattach", b" 2\n"):  # lines cut anywhere, three writes
            proc.stdin.write(piece)
            proc.stdin.flush()
            time.sleep(0.3)
        said = [read_line(proc.stderr.fileno()) for _ in range(3)]
        assert [re.search(r"object under magnet (\S+),", s).group(1) for s in said] == ["1", "none", "2"], said
        proc.stdin.close()
        assert "stdin ended" in read_line(proc.stderr.fileno())
        time.sleep(0.5)  # a few polls past the end of stdin
        r = subprocess.run(
            [sys.executable, "-m", "dualcarry", "gripper", "status", "--port", port, "--timeout", "0.2", "--json"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 0, r.stderr
        assert proc.poll() is None
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(10) == 143
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_emulate_scripted_through_a_fifo_one_writer_after_another(tmp_path):
    """`emulate < ctl.fifo &` then `echo ... > ctl.fifo` once per command: each writer's end is an end of stdin,
    said once, and the next writer's lines are read too; `q` ends it with exit 0."""
    fifo = tmp_path / "ctl.fifo"
    os.mkfifo(fifo)
    proc = subprocess.Popen(
        ["bash", "-c", f'exec {PY} gripper emulate --link port < "{fifo}"'],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        fifo.write_text("attach\n")  # opening the FIFO lets the shell's redirection through
        read_line(proc.stdout.fileno())  # the port
        read_line(proc.stderr.fileno())  # the banner
        assert "object under magnet 1+2" in read_line(proc.stderr.fileno())
        assert "stdin ended" in read_line(proc.stderr.fileno())
        for command, state in (("detach 2", "1"), ("toggle 1", "none")):
            time.sleep(0.5)  # the emulator sits at the end of stdin, polling
            fifo.write_text(command + "\n")
            line = read_line(proc.stderr.fileno())
            assert f"object under magnet {state}," in line, (command, line)
        fifo.write_text("q\n")
        assert proc.wait(10) == 0
        rest = proc.stderr.read().decode()
        assert "stdin ended" not in rest and "Traceback" not in rest  # said once, at the first writer's end
        assert not os.path.lexists(tmp_path / "port")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
