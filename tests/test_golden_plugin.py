"""The pytest plugin: the `golden` fixture and --update-goldens, run in an inner pytest."""

from __future__ import annotations

import shutil
from pathlib import Path

pytest_plugins = ["pytester"]

SHADER = Path(__file__).parent / "golden_fixtures" / "sphere" / "sphere.glsl"

USER_TEST = '''
def test_sphere(golden):
    golden.check("shaders/sphere.glsl", times=[0.5, 1.0], size=(160, 90))


def test_sphere_mouse(golden):
    golden.check("shaders/sphere.glsl", frame=30, fps=30, mouse=(120, 45), size=(160, 90),
                 name="mouse", rmse=2.0)
'''


def test_fixture_update_then_check_then_fail(pytester, monkeypatch):
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    (pytester.path / "shaders").mkdir()
    shutil.copy(SHADER, pytester.path / "shaders" / "sphere.glsl")
    pytester.makepyfile(test_user=USER_TEST)

    # no references yet: each failure says so, and how to make them
    r = pytester.runpytest_subprocess("-q")
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines([
        "*golden/test_sphere_t0.5.png: error: test_sphere t=0.5: no reference yet - expected "
        "for a new case; create it with `pytest --update-goldens`",
        "    actual: *golden-results/test_sphere/test_sphere_t0.5.actual.png",
    ])

    r = pytester.runpytest_subprocess("-q", "--update-goldens")
    r.assert_outcomes(passed=2)
    refs = sorted(p.name for p in (pytester.path / "golden").glob("*.png"))
    assert refs == ["mouse_f30.png", "test_sphere_t0.5.png", "test_sphere_t1.png"]

    pytester.runpytest_subprocess("-q").assert_outcomes(passed=2)

    src = pytester.path / "shaders" / "sphere.glsl"
    src.write_text(src.read_text().replace("#define RADIUS 1.0", "#define RADIUS 1.05"))
    r = pytester.runpytest_subprocess("-q")
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines([
        "*golden/test_sphere_t0.5.png: error: test_sphere t=0.5: rmse 9.188 > 1.500; "
        "differing pixels (> 2/255) 4.01% > 0.5%",
        "    actual: *test_sphere_t0.5.actual.png",
        "    expected: *test_sphere_t0.5.expected.png",
        "    diff: *test_sphere_t0.5.diff.png",
        "    triptych: *golden-results/test_sphere/test_sphere_t0.5.triptych.png",
    ])
    r.stdout.fnmatch_lines(["*golden/mouse_f30.png: error: mouse frame 30: rmse 7.449 > 2.000*"])
    assert (pytester.path / "golden-results/test_sphere/test_sphere_t1.triptych.png").is_file()


def test_unknown_tolerance_is_a_type_error(pytester):
    (pytester.path / "s.glsl").write_text(SHADER.read_text())
    pytester.makepyfile(test_user='''
def test_x(golden):
    golden.check("s.glsl", rmsee=3)
''')
    r = pytester.runpytest_subprocess("-q")
    r.assert_outcomes(failed=1)
    r.stdout.fnmatch_lines(["*TypeError: golden.check() got unknown tolerance *rmsee*"])


def test_update_goldens_reports_what_it_wrote(pytester, monkeypatch):
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    (pytester.path / "s.glsl").write_text(SHADER.read_text())
    pytester.makepyfile(test_user='''
def test_s(golden):
    golden.check("s.glsl", times=[0.5, 1.0], size=(32, 18))
''')
    r = pytester.runpytest_subprocess("-q", "--update-goldens")
    r.assert_outcomes(passed=1)
    r.stdout.fnmatch_lines(["*= golden references =*", "added    */golden/test_s_t0.5.png",
                            "added    */golden/test_s_t1.png",
                            "2 added, 0 changed, 0 kept, 0 unchanged"])
    r = pytester.runpytest_subprocess("-q", "--update-goldens")
    r.stdout.fnmatch_lines(["0 added, 0 changed, 0 kept, 2 unchanged"])
    r = pytester.runpytest_subprocess("-q")  # a plain run reports no references
    assert "golden references" not in r.stdout.str()


def test_a_failure_is_printed_once_without_chaining(pytester):
    (pytester.path / "bad.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = x; }\n")
    pytester.makepyfile(test_user='''
def test_missing(golden):
    golden.check("nope.glsl")


def test_bad(golden):
    golden.check("bad.glsl")


def test_nan(golden):
    golden.check("bad.glsl", time=float("nan"))
''')
    r = pytester.runpytest_subprocess("-q")
    r.assert_outcomes(failed=3)
    out = r.stdout.str().split("short test summary info")[0]
    assert "During handling of the above exception" not in out
    assert out.count("nope.glsl: error: no such file, shader folder or chapter") == 1
    assert out.count("error: `x' undeclared") == 1
    assert out.count("error: time must be a finite number at least 0 and at most 2.14748e+06, "
                     "got nan") == 1
