"""The command answers at once and a Ctrl-C at any moment of its start is one line: `issrl --help`
and `--version` import no numerical library, and a SIGINT while a command imports its libraries,
builds its task or runs its first trials ends with exit status 130 and one line."""

import signal
import subprocess
import sys
import time

import pytest

HEAVY = ("numpy", "gymnasium", "scipy", "sklearn", "matplotlib", "torch", "rich")


def test_the_parser_of_help_and_version_imports_no_numerical_library():
    probe = ("import sys; from issrl.cli import build_parser; build_parser(); "
             f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_help_and_version_answer():
    version = subprocess.run([sys.executable, "-m", "issrl.cli", "--version"], capture_output=True, text=True)
    assert version.returncode == 0 and version.stdout.startswith("issrl 0.")
    listing = subprocess.run([sys.executable, "-m", "issrl.cli", "--help"], capture_output=True, text=True)
    assert listing.returncode == 0
    for command in ("shoot", "figure", "reproduce", "compare", "calibrate", "play", "demo"):
        assert command in listing.stdout


# The command, started by a Python that says when it is about to run it, as the console script
# does once it has imported `issrl.cli` (two light modules, `test_the_parser_...` above): a signal
# before that lands in the interpreter's own start-up, which no program can catch.
_STARTED = "import sys; from issrl.cli import main; print('started', flush=True); sys.exit(main(sys.argv[1:]))"


def _interruptible() -> None:
    """In the child before it runs: a Ctrl-C ends it as it would in a terminal, even where this
    suite was started in the background by a shell without job control, whose children inherit
    SIGINT ignored (and Python then keeps it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
@pytest.mark.parametrize("after_s", [0.0, 0.1, 0.5, 1.0, 2.0, 3.0])
def test_a_ctrl_c_at_any_moment_of_the_start_is_one_line_and_exit_130(tmp_path, after_s):
    command = [sys.executable, "-c", _STARTED, "shoot", "--start", "easy", "--trials", "400", "--out", str(tmp_path)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=_interruptible)
    assert process.stdout.readline() == "started\n"
    time.sleep(after_s)  # the moment under test, not a wait: every moment must end alike
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("issrl: interrupted")
