"""How the `shadertoy` process ends (cli.main): the exit status, the exit handlers and the
standard streams as `sys.exit` gives them, without the interpreter's teardown; a thread still
running is joined as Python would. The CLI's numpy runs OpenBLAS on one thread unless told."""

from __future__ import annotations

import os
import subprocess
import sys

ENV = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}


def python(code: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, env=env or ENV)


def test_exit_runs_the_handlers_and_flushes_piped_output():
    r = python("import atexit, sys\n"
               "from shadertoy_cli.cli import _exit_now\n"
               "atexit.register(lambda: print('handler ran'))\n"
               "sys.stdout.write('x' * 100_000)\n"  # buffered: the pipe is not a terminal
               "sys.stderr.write('to stderr')\n"
               "_exit_now(3)\n"
               "print('returned')\n")
    assert r.returncode == 3
    assert r.stdout == "x" * 100_000 + "handler ran\n"
    assert r.stderr == "to stderr"


def test_a_running_thread_is_left_to_pythons_own_exit():
    r = python("import threading, time\n"
               "from shadertoy_cli.cli import _exit_now\n"
               "t = threading.Thread(target=lambda: (time.sleep(0.3), print('joined')))\n"
               "t.start()\n"
               "_exit_now(3)\n"
               "print('returned', flush=True)\n")
    assert r.returncode == 0
    assert r.stdout == "returned\njoined\n"


def test_the_commands_status_and_words_are_kept():
    r = subprocess.run([sys.executable, "-c", "from shadertoy_cli.cli import main; main()",
                        "render", "no-such-shader.glsl", "-o", "x.png"],
                       capture_output=True, text=True, timeout=60, env=ENV)
    assert r.returncode == 1
    assert r.stdout == ""
    assert r.stderr.startswith("no-such-shader.glsl: error: no such file")
    r = subprocess.run([sys.executable, "-c", "from shadertoy_cli.cli import main; main()",
                        "render", "--size", "0x0"], capture_output=True, text=True, timeout=60,
                       env=ENV)
    assert r.returncode == 2
    assert "Usage:" in r.stderr


def test_openblas_runs_one_thread_unless_the_user_says():
    code = ("import os, sys\n"
            "from shadertoy_cli.cli import main\n"
            "sys.argv = ['shadertoy', '--version']\n"
            "import atexit\n"
            "atexit.register(lambda: print(os.environ['OPENBLAS_NUM_THREADS']))\n"
            "main()\n")
    assert python(code).stdout.splitlines()[-1] == "1"
    assert python(code, dict(ENV, OPENBLAS_NUM_THREADS="4")).stdout.splitlines()[-1] == "4"
