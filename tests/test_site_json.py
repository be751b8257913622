"""`shadertoy import` / `shadertoy export`: the site's JSON to a shader folder and back.

Pure Python, no GL: round trips on hand-written JSONs shaped like the site's (fixtures in
tests/site_json_fixtures/), and every hostile-input case with its exact message and exit code.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.manifest import load_shader_manifest
from shadertoy_cli.shader import load_folder
from shadertoy_cli.site.folder import IMPORT_MARK
from shadertoy_cli.site.json_io import parse_shader, select_shader

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

FIXTURES = Path(__file__).parent / "site_json_fixtures"
MEDIA = FIXTURES / "media"
NAMES = ("multipass_api", "player_export", "sound_media")
TEX = "3083c722c0c738cad0f468383167a0d246f91af2bfa373e9c5c094fb8c8413e0.png"
CUBE = "94284d43be78f00eb6b298e6d78656a1b34e2b91b34940d02f1ca8b22310e8a0"
VOL = "27012b4eadd0c3ce12498b867058e4f717ce79e10a99568cca461682d84a4b04.bin"


def run(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def fixture(name: str) -> dict:
    return json.loads((FIXTURES / f"{name}.json").read_text(encoding="utf-8"))


def shader_of(data: dict) -> dict:
    return data.get("Shader", data)


def write_json(tmp_path: Path, data, name: str = "s.json") -> str:
    p = tmp_path / name
    p.write_text(json.dumps(data), encoding="utf-8")
    return str(p)


def normalise(data) -> dict:
    """What must survive a round trip: per pass (by its canonical name) the code and each
    channel's binding (kind + buffer / media file name / media kind) and sampler settings."""
    shader = select_shader(data, "<test>")
    site = parse_shader(shader, "<test>")
    out = {}
    for name, code in site.code.items():
        chans = {}
        for i, ch in enumerate(site.channels.get(name, (None,) * 4)):
            if ch is not None:
                chans[i] = (ch.kind.value, Path(ch.source).name, ch.sampler)
        out[name] = (code, chans)
    return {"passes": out, "meta": site.meta}


def folder_files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


# --- import ---------------------------------------------------------------------------------

def test_import_multipass_api_response(tmp_path):
    dest = tmp_path / "feedback"
    r = run("import", str(FIXTURES / "multipass_api.json"), str(dest), "--media", str(MEDIA))
    assert r.exit_code == 0, r.output
    assert r.output == f"{dest}\n"
    assert sorted(folder_files(dest)) == ["buffer_a.glsl", "buffer_b.glsl", "common.glsl",
                                          "image.glsl", f"media/{TEX}", "shadertoy.toml"]
    src = {rp["name"]: rp["code"] for rp in fixture("multipass_api")["Shader"]["renderpass"]}
    assert (dest / "buffer_a.glsl").read_text(encoding="utf-8") == src["Buffer A"]
    assert (dest / "common.glsl").read_text(encoding="utf-8") == src["Common"]
    assert (dest / "media" / TEX).read_bytes() == (MEDIA / TEX).read_bytes()
    toml = tomllib.loads((dest / "shadertoy.toml").read_text(encoding="utf-8"))
    assert toml["name"] == "Feedback smear" and toml["author"] == "example_author"
    assert toml["id"] == "Xt3cWr" and toml["tags"] == ["feedback", "multipass", "keyboard"]
    assert toml["description"].endswith("space to clear.\nUses a noise texture.")
    assert toml["buffer_a"] == {
        "iChannel0": {"pass": "Buffer A", "filter": "linear", "wrap": "clamp", "vflip": True,
                      "srgb": False},
        "iChannel1": {"texture": f"media/{TEX}", "filter": "mipmap", "wrap": "repeat",
                      "vflip": True, "srgb": False},
        "iChannel3": {"keyboard": True, "filter": "nearest", "wrap": "clamp", "vflip": True,
                      "srgb": False},
    }
    assert toml["buffer_b"]["iChannel0"]["vflip"] is False
    shader = load_folder(dest)
    assert set(shader.passes) == {"Image", "Buffer A", "Buffer B", "Common"}
    assert shader.title == "Feedback smear"


def test_import_player_export_with_asset_ids_cubemap_pass_and_volume(tmp_path):
    dest = tmp_path / "sky"
    r = run("import", str(FIXTURES / "player_export.json"), str(dest), "--media", str(MEDIA))
    assert r.exit_code == 0, r.output
    files = folder_files(dest)
    assert sorted(files) == sorted(
        ["buffer_b.glsl", "cube_a.glsl", "image.glsl", "shadertoy.toml", f"media/{VOL}",
         f"media/{CUBE}/{CUBE}.png"] + [f"media/{CUBE}/{CUBE}_{k}.png" for k in range(1, 6)])
    # the six faces sort by name in the site's face order (+X, -X, +Y, -Y, +Z, -Z)
    faces = sorted(p.name for p in (dest / "media" / CUBE).iterdir())
    assert faces == [f"{CUBE}.png"] + [f"{CUBE}_{k}.png" for k in range(1, 6)]
    for k, face in enumerate(faces):
        src = MEDIA / (f"{CUBE}.png" if k == 0 else f"{CUBE}_{k}.png")
        assert files[f"media/{CUBE}/{face}"] == src.read_bytes()
    man = load_shader_manifest(dest)
    img = man.channels["Image"]
    assert (img[0].kind.value, img[0].source) == ("cubemap", "Cube A")
    assert img[1].kind.value == "cubemap" and img[1].source == str(dest / "media" / CUBE)
    assert img[1].sampler.srgb is True and img[1].sampler.vflip is False
    assert img[2].kind.value == "volume" and Path(img[2].source).name == VOL
    assert (img[3].kind.value, img[3].source, img[3].sampler.filter) == ("buffer", "Buffer B",
                                                                          "nearest")


def test_import_offline_media_become_media_entries_with_a_note(tmp_path):
    dest = tmp_path / "beeps"
    src = FIXTURES / "sound_media.json"
    r = run("import", str(src), str(dest))
    assert r.exit_code == 0, r.output
    assert r.output == (
        f"{src}: note: renderpass[0].inputs[2].src: music '/media/a/29de534ed5e4a6a224d2dfffab2"
        "40f2e19a9d95f5e39de8898e850efdb2a99de.mp3' cannot play offline; bound as media = "
        "\"music\"\n" f"{dest}\n")
    toml = tomllib.loads((dest / "shadertoy.toml").read_text(encoding="utf-8"))
    assert {k: v["media"] for k, v in toml["image"].items()} == {
        "iChannel0": "webcam", "iChannel1": "mic", "iChannel3": "music"}
    assert sorted(folder_files(dest)) == ["image.glsl", "shadertoy.toml", "sound.glsl"]


def test_import_without_media_names_every_missing_file_in_one_line(tmp_path):
    dest = tmp_path / "sky"
    src = FIXTURES / "player_export.json"
    r = run("import", str(src), str(dest))
    assert r.exit_code == 1
    names = [f"{CUBE}.png (renderpass[0].inputs[1])"] + [
        f"{CUBE}_{k}.png (renderpass[0].inputs[1])" for k in range(1, 6)] + [
        f"{VOL} (renderpass[0].inputs[2])"]
    assert r.output == (f"{src}: error: 7 media files not found (no --media DIR given): "
                        f"{', '.join(names)}\n")
    assert list(tmp_path.iterdir()) == []


def test_import_with_some_media_missing_lists_only_those(tmp_path):
    media = tmp_path / "m"
    media.mkdir()
    (media / f"{CUBE}.png").write_bytes(b"x")
    (media / VOL).write_bytes(b"x")
    r = run("import", str(FIXTURES / "player_export.json"), str(tmp_path / "out"),
            "--media", str(media))
    assert r.exit_code == 1
    assert r.output.endswith(f"5 media files not found in {media}: " + ", ".join(
        f"{CUBE}_{k}.png (renderpass[0].inputs[1])" for k in range(1, 6)) + "\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m"]


def test_media_is_found_in_a_mirror_of_the_sites_media_folder(tmp_path):
    (tmp_path / "mirror" / "a").mkdir(parents=True)
    (tmp_path / "mirror" / "a" / TEX).write_bytes((MEDIA / TEX).read_bytes())
    r = run("import", str(FIXTURES / "multipass_api.json"), str(tmp_path / "o"),
            "--media", str(tmp_path / "mirror"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "media" / TEX).read_bytes() == (MEDIA / TEX).read_bytes()


def test_media_option_must_be_a_directory(tmp_path):
    r = run("import", str(FIXTURES / "multipass_api.json"), str(tmp_path / "o"),
            "--media", str(tmp_path / "nope"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'nope'}: error: --media must be a "
                                          "directory\n")


# --- round trips ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_round_trip_json_folder_json_keeps_code_names_bindings_samplers(name, tmp_path):
    src = FIXTURES / f"{name}.json"
    assert run("import", str(src), str(tmp_path / "a"), "--media", str(MEDIA)).exit_code == 0
    out = tmp_path / "a.json"
    r = run("export", str(tmp_path / "a"), "-o", str(out))
    assert (r.exit_code, r.output) == (0, f"{out}\n")
    exported = json.loads(out.read_text(encoding="utf-8"))
    assert normalise(exported) == normalise(fixture(name))
    # and the export imports again to the very same folder, taking the media from the first
    media = tmp_path / "a" / "media"
    r = run("import", str(out), str(tmp_path / "b"), *(["--media", str(media)] if
                                                       media.is_dir() else []))
    assert r.exit_code == 0, r.output
    assert folder_files(tmp_path / "b") == folder_files(tmp_path / "a")


def test_export_looks_like_the_sites_json(tmp_path):
    run("import", str(FIXTURES / "multipass_api.json"), str(tmp_path / "a"), "--media",
        str(MEDIA))
    run("export", str(tmp_path / "a"), "-o", str(tmp_path / "a.json"))
    data = json.loads((tmp_path / "a.json").read_text(encoding="utf-8"))
    s = data["Shader"]
    assert s["ver"] == "0.1"
    assert s["info"] == {"id": "Xt3cWr", "name": "Feedback smear", "username": "example_author",
                         "description": fixture("multipass_api")["Shader"]["info"][
                             "description"], "tags": ["feedback", "multipass", "keyboard"]}
    assert [(p["name"], p["type"], p["outputs"]) for p in s["renderpass"]] == [
        ("Image", "image", [{"id": 37, "channel": 0}]),
        ("Common", "common", []),
        ("Buffer A", "buffer", [{"id": 257, "channel": 0}]),
        ("Buffer B", "buffer", [{"id": 258, "channel": 0}]),
    ]
    a = s["renderpass"][2]
    assert a["inputs"] == [
        {"id": 257, "src": "/media/previz/buffer00.png", "ctype": "buffer", "channel": 0,
         "sampler": {"filter": "linear", "wrap": "clamp", "vflip": "true", "srgb": "false",
                     "internal": "byte"}, "published": 1},
        {"id": None, "src": f"/media/a/{TEX}", "ctype": "texture", "channel": 1,
         "sampler": {"filter": "mipmap", "wrap": "repeat", "vflip": "true", "srgb": "false",
                     "internal": "byte"}, "published": 1},
        {"id": 33, "src": "/presets/tex00.jpg", "ctype": "keyboard", "channel": 3,
         "sampler": {"filter": "nearest", "wrap": "clamp", "vflip": "true", "srgb": "false",
                     "internal": "byte"}, "published": 1},
    ]
    assert a["description"] == ""


def test_export_to_stdout_is_the_json_itself_and_writes_no_file(tmp_path, monkeypatch):
    run("import", str(FIXTURES / "multipass_api.json"), str(tmp_path / "a"), "--media",
        str(MEDIA))
    run("export", str(tmp_path / "a"), "-o", str(tmp_path / "a.json"))
    monkeypatch.chdir(tmp_path)
    r = run("export", "a", "-o", "-")
    assert r.exit_code == 0, r.output
    # the same JSON the file holds (the name comes from the folder, given relatively here)
    assert json.loads(r.stdout) == json.loads((tmp_path / "a.json").read_text(encoding="utf-8"))
    assert not (tmp_path / "-").exists()


def test_export_cube_a_and_cubemap_folder(tmp_path):
    run("import", str(FIXTURES / "player_export.json"), str(tmp_path / "a"), "--media",
        str(MEDIA))
    run("export", str(tmp_path / "a"), "-o", str(tmp_path / "a.json"))
    s = json.loads((tmp_path / "a.json").read_text(encoding="utf-8"))["Shader"]
    assert [p["name"] for p in s["renderpass"]] == ["Image", "Buffer B", "Cube A"]
    assert s["renderpass"][2]["outputs"] == [{"id": "4dX3Rr", "channel": 0}]
    ins = s["renderpass"][0]["inputs"]
    assert [(i["id"], i["src"], i["ctype"]) for i in ins] == [
        ("4dX3Rr", "/media/previz/cubemap00.png", "cubemap"),
        (None, f"/media/a/{CUBE}.png", "cubemap"),
        (None, f"/media/a/{VOL}", "volume"),
        (258, "/media/previz/buffer01.png", "buffer"),
    ]


def test_export_of_a_hand_written_folder(tmp_path):
    (tmp_path / "f" / "tex").mkdir(parents=True)
    (tmp_path / "f" / "tex" / "rock.png").write_bytes((MEDIA / TEX).read_bytes())
    (tmp_path / "f" / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) "
                                               "{ c = texture(iChannel0, f); }\n")
    (tmp_path / "f" / "shadertoy.toml").write_text(
        '[image]\niChannel0 = { texture = "tex/rock.png" }\niChannel1 = { media = "webcam" }\n')
    r = run("export", str(tmp_path / "f"), "-o", str(tmp_path / "f.json"))
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "f.json").read_text(encoding="utf-8"))["Shader"]
    assert s["info"]["name"] == "f"
    assert [(i["src"], i["ctype"], i["sampler"]["filter"]) for i in
            s["renderpass"][0]["inputs"]] == [("/media/a/rock.png", "texture", "mipmap"),
                                               ("", "webcam", "mipmap")]
    r = run("import", str(tmp_path / "f.json"), str(tmp_path / "g"), "--media",
            str(tmp_path / "f" / "tex"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "g" / "media" / "rock.png").read_bytes() == (MEDIA / TEX).read_bytes()


def test_export_errors(tmp_path):
    r = run("export", str(tmp_path / "nope"), "-o", str(tmp_path / "x.json"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'nope'}: error: not a shader folder\n")
    (tmp_path / "empty").mkdir()
    r = run("export", str(tmp_path / "empty"), "-o", str(tmp_path / "x.json"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'empty'}: error: no image.glsl in this "
                                          "folder\n")
    assert not (tmp_path / "x.json").exists()
    r = run("export", str(tmp_path / "empty"))
    assert r.exit_code == 2 and "Missing option '-o'" in r.output


# --- the JSON shapes found in the wild ------------------------------------------------------

def test_shapes_wrapped_bare_list_results_and_renderpass_list(tmp_path):
    s = fixture("multipass_api")["Shader"]
    want = normalise(s)
    for i, data in enumerate([s, [{"Shader": s}], [s], {"Shaders": 1, "Results": [s]}]):
        dest = tmp_path / f"o{i}"
        r = run("import", write_json(tmp_path, data, f"{i}.json"), str(dest), "--media",
                str(MEDIA))
        assert r.exit_code == 0, r.output
        out = tmp_path / f"{i}.out.json"
        assert run("export", str(dest), "-o", str(out)).exit_code == 0
        assert normalise(json.loads(out.read_text(encoding="utf-8"))) == want
    # the player's bare renderpass list (no info)
    r = run("import", write_json(tmp_path, s["renderpass"], "rp.json"), str(tmp_path / "rp"),
            "--media", str(MEDIA))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "rp" / "shadertoy.toml").read_text().startswith(IMPORT_MARK +
                                                                         "\n[image]\n")


def test_a_list_of_several_shaders_needs_id(tmp_path):
    a, b = fixture("multipass_api")["Shader"], fixture("sound_media")
    path = write_json(tmp_path, [a, b])
    r = run("import", path, str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{path}: error: the list holds 2 shaders (Xt3cWr, "
                                          "lsX3zH); choose one with --id\n")
    r = run("import", path, str(tmp_path / "o"), "--id", "nope")
    assert (r.exit_code, r.output) == (1, f"{path}: error: no shader with id 'nope' in the list "
                                          "(ids: Xt3cWr, lsX3zH)\n")
    r = run("import", path, str(tmp_path / "o"), "--id", "lsX3zH")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "sound.glsl").is_file()


def test_api_error_answer(tmp_path):
    path = write_json(tmp_path, {"Error": "Shader not found"})
    r = run("import", path, str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{path}: error: the site answered with an error: "
                                          "Shader not found\n")


def test_buffers_found_by_output_id_name_or_src(tmp_path):
    s = fixture("multipass_api")["Shader"]
    rps = s["renderpass"]
    rps[1]["name"] = "whatever"  # Buffer A known by its output id 257
    del rps[2]["outputs"]
    rps[2]["name"] = "Buf B"  # Buffer B known by its name
    rps[0]["inputs"][0]["id"] = "ignored"  # known by src buffer00.png
    rps[0]["inputs"][1] = {"id": "XsXGR8", "ctype": "buffer", "channel": 2}  # by asset id
    site = parse_shader(s, "x")
    assert set(site.code) == {"Image", "Buffer A", "Buffer B", "Common"}
    img = site.channels["Image"]
    assert (img[0].source, img[2].source) == ("Buffer A", "Buffer B")
    assert img[2].sampler.filter == "mipmap"  # sampler missing: the site's defaults


def test_metadata_is_cleaned_for_toml_and_survives(tmp_path):
    s = fixture("sound_media")
    s["Shader"]["info"]["name"] = 'Quotes " and \\ back\x01slash\r\n\u202e'
    s["Shader"]["info"]["description"] = "tab\there\x7f\nline\x00"
    r = run("import", write_json(tmp_path, s), str(tmp_path / "o"))
    assert r.exit_code == 0, r.output
    man = load_shader_manifest(tmp_path / "o")
    assert man.meta["name"] == 'Quotes " and \\ backslash\n\u202e'
    assert man.meta["description"] == "tab\there\nline"


def test_empty_common_and_pass_descriptions_are_noted(tmp_path):
    s = fixture("multipass_api")
    s["Shader"]["renderpass"][3]["code"] = "  \n"
    s["Shader"]["renderpass"][1]["description"] = "what A does"
    s["Shader"]["renderpass"][1]["inputs"][1]["sampler"]["internal"] = "float"
    path = write_json(tmp_path, s)
    r = run("import", path, str(tmp_path / "o"), "--media", str(MEDIA))
    assert r.exit_code == 0, r.output
    assert r.output == (f"{path}: note: renderpass[1]: the pass description is not kept\n"
                        f"{path}: note: renderpass[3]: empty Common pass left out\n"
                        f"{path}: note: renderpass[1].inputs[1].sampler.internal: 'float' is not "
                        "kept (exported as \"byte\")\n"
                        f"{tmp_path / 'o'}\n")
    assert not (tmp_path / "o" / "common.glsl").exists()


# --- the destination ------------------------------------------------------------------------

def test_refuses_a_non_empty_dir_without_force(tmp_path):
    dest = tmp_path / "o"
    dest.mkdir()
    (dest / "image.glsl").write_text("old")
    src = str(FIXTURES / "sound_media.json")
    r = run("import", src, str(dest))
    assert (r.exit_code, r.output) == (1, f"{dest}: error: directory is not empty (use --force "
                                          "to replace it)\n")
    assert sorted(p.name for p in dest.iterdir()) == ["image.glsl"]
    r = run("import", src, str(dest), "--force")  # a folder of pass files only: replaced
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in dest.iterdir()) == ["image.glsl", "shadertoy.toml",
                                                      "sound.glsl"]
    assert (dest / "image.glsl").read_text() != "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # no temp dirs left


def test_an_empty_existing_dir_is_used(tmp_path):
    (tmp_path / "o").mkdir()
    assert run("import", str(FIXTURES / "sound_media.json"), str(tmp_path / "o")).exit_code == 0
    assert (tmp_path / "o" / "image.glsl").is_file()


def test_dest_that_is_a_file(tmp_path):
    (tmp_path / "o").write_text("x")
    r = run("import", str(FIXTURES / "sound_media.json"), str(tmp_path / "o"), "--force")
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'o'}: error: exists and is not a "
                                          "directory\n")


def test_missing_parents_are_created(tmp_path):
    dest = tmp_path / "a" / "b" / "c"
    assert run("import", str(FIXTURES / "sound_media.json"), str(dest)).exit_code == 0
    assert (dest / "sound.glsl").is_file()


# --- hostile and malformed input ------------------------------------------------------------

def _mp(data: dict) -> dict:
    return data["Shader"]


BIG = "x" * ((1 << 20) + 1)
HOSTILE = [
    # paths that would escape the folder
    ("buffer name with ..", lambda d: (_mp(d)["renderpass"][2].update(name="../../etc"),
                                       _mp(d)["renderpass"][2].pop("outputs")),
     "renderpass[2].name: '../../etc' is not a buffer name (Buffer A-D) and the pass has no "
     "output id"),
    ("media src with ..", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/../../../etc/passwd"),
     "renderpass[1].inputs[1].src: '/media/a/../../../etc/passwd': the file name must be plain "
     "ASCII letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("media src dot-dot name", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/..png"),
     "renderpass[1].inputs[1].src: '/media/a/..png': the file name must be plain ASCII "
     "letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("absolute media src", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/etc/passwd"),
     "renderpass[1].inputs[1].src: '/etc/passwd' is not a site media path like /media/a/<file>"),
    ("file url", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="file:///etc/passwd"),
     "renderpass[1].inputs[1].src: 'file:///etc/passwd' is not a site media path like "
     "/media/a/<file>"),
    ("NUL in src", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/x\u0000.png"),
     "renderpass[1].inputs[1].src: '/media/a/x\\x00.png': the file name must be plain ASCII "
     "letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("fullwidth unicode in src", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/\uff0e\uff0e\uff0fx.png"),
     "renderpass[1].inputs[1].src: '/media/a/\uff0e\uff0e\uff0fx.png': the file name must be "
     "plain ASCII letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("subfolder in src", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/sub/x.png"),
     "renderpass[1].inputs[1].src: '/media/a/sub/x.png': the file name must be plain ASCII "
     "letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("backslash in src", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        src="/media/a/..\\..\\x.png"),
     "renderpass[1].inputs[1].src: '/media/a/..\\\\..\\\\x.png': the file name must be plain "
     "ASCII letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    ("cubemap src with ..", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(
        ctype="cubemap", src="/media/a/../x.jpg"),
     "renderpass[1].inputs[1].src: '/media/a/../x.jpg': the file name must be plain ASCII "
     "letters, digits, '.', '_' or '-' with an extension, inside /media/a/"),
    # absurd sizes
    ("code over 1 MiB", lambda d: _mp(d)["renderpass"][0].update(code=BIG),
     "renderpass[0].code: is 1048577 bytes; a pass's code is at most 1048576 bytes"),
    ("nine passes", lambda d: _mp(d)["renderpass"].extend(_mp(d)["renderpass"][3:4] * 5),
     "renderpass: has 9 passes; a shader has at most 8"),
    ("five inputs", lambda d: _mp(d)["renderpass"][0]["inputs"].extend(
        _mp(d)["renderpass"][0]["inputs"][:1] * 3),
     "renderpass[0].inputs: has 5 inputs; a pass has at most 4 (iChannel0-3)"),
    ("channel 4", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel=4),
     "renderpass[2].inputs[0].channel: must be 0-3, not 4"),
    ("channel -1", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel=-1),
     "renderpass[2].inputs[0].channel: must be 0-3, not -1"),
    ("huge channel", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel=10 ** 20),
     f"renderpass[2].inputs[0].channel: must be 0-3, not {10 ** 20}"),
    # wrong types
    ("channel as string", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel="0"),
     "renderpass[2].inputs[0].channel: must be an integer, not a string"),
    ("channel as bool", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel=True),
     "renderpass[2].inputs[0].channel: must be an integer, not true/false"),
    ("channel as float", lambda d: _mp(d)["renderpass"][2]["inputs"][0].update(channel=1.0),
     "renderpass[2].inputs[0].channel: must be an integer, not a float"),
    ("renderpass not a list", lambda d: _mp(d).update(renderpass={"a": 1}),
     "renderpass: must be a list, not an object"),
    ("pass not an object", lambda d: _mp(d)["renderpass"].__setitem__(1, "Buffer A"),
     "renderpass[1]: must be an object, not a string"),
    ("inputs not a list", lambda d: _mp(d)["renderpass"][0].update(inputs="none"),
     "renderpass[0].inputs: must be a list, not a string"),
    ("input not an object", lambda d: _mp(d)["renderpass"][0]["inputs"].__setitem__(0, None),
     "renderpass[0].inputs[0]: must be an object, not null"),
    ("sampler not an object", lambda d: _mp(d)["renderpass"][0]["inputs"][0].update(
        sampler=[]), "renderpass[0].inputs[0].sampler: must be an object, not a list"),
    ("vflip yes", lambda d: _mp(d)["renderpass"][0]["inputs"][0]["sampler"].update(vflip="yes"),
     "renderpass[0].inputs[0].sampler.vflip: must be \"true\" or \"false\", not 'yes'"),
    ("filter bilinear", lambda d: _mp(d)["renderpass"][0]["inputs"][1]["sampler"].update(
        filter="bilinear"),
     "renderpass[0].inputs[1].sampler.filter: must be one of nearest, linear, mipmap, not "
     "'bilinear'"),
    ("wrap mirror", lambda d: _mp(d)["renderpass"][0]["inputs"][1]["sampler"].update(
        wrap="mirror"),
     "renderpass[0].inputs[1].sampler.wrap: must be one of clamp, repeat, not 'mirror'"),
    ("code a number", lambda d: _mp(d)["renderpass"][0].update(code=5),
     "renderpass[0].code: must be a string, not an integer"),
    ("info a list", lambda d: _mp(d).update(info=[]), "info: must be an object, not a list"),
    ("name a number", lambda d: _mp(d)["info"].update(name=3),
     "info.name: must be a string, not an integer"),
    ("tag a number", lambda d: _mp(d)["info"].update(tags=["a", 2]),
     "info.tags[1]: must be a string, not an integer"),
    ("output id unknown", lambda d: _mp(d)["renderpass"][1].update(outputs=[{"id": 999,
                                                                             "channel": 0}]),
     "renderpass[1].outputs[0].id: 999 is not a buffer's output id (257-260 or 4dXGR8, XsXGR8, "
     "4sXGR8, XdfGR8)"),
    ("output a string", lambda d: _mp(d)["renderpass"][1].update(outputs=["257"]),
     "renderpass[1].outputs[0]: must be an object, not a string"),
    # missing keys
    ("no renderpass", lambda d: _mp(d).pop("renderpass"),
     "(top level): missing key 'renderpass'"),
    ("no code", lambda d: _mp(d)["renderpass"][0].pop("code"),
     "renderpass[0]: missing key 'code'"),
    ("no type", lambda d: _mp(d)["renderpass"][0].pop("type"),
     "renderpass[0]: missing key 'type'"),
    ("no channel", lambda d: _mp(d)["renderpass"][0]["inputs"][0].pop("channel"),
     "renderpass[0].inputs[0]: missing key 'channel'"),
    ("no ctype", lambda d: _mp(d)["renderpass"][0]["inputs"][0].pop("ctype"),
     "renderpass[0].inputs[0]: missing key 'type'"),
    # malformed structure
    ("unknown pass type", lambda d: _mp(d)["renderpass"][0].update(type="vr"),
     "renderpass[0].type: unknown pass type 'vr' (known: image, buffer, common, sound, cubemap)"),
    ("unknown ctype", lambda d: _mp(d)["renderpass"][0]["inputs"][0].update(ctype="gamepad"),
     "renderpass[0].inputs[0].ctype: unknown input type 'gamepad' (known: texture, cubemap, "
     "volume, buffer, keyboard, webcam, mic, music, musicstream, video, soundcloud)"),
    ("two image passes", lambda d: _mp(d)["renderpass"].append(_mp(d)["renderpass"][0]),
     "renderpass[4]: a second Image pass (the first is renderpass[0])"),
    ("two Buffer A", lambda d: _mp(d)["renderpass"][2].update(outputs=[{"id": "4dXGR8",
                                                                        "channel": 0}]),
     "renderpass[2]: a second Buffer A pass (the first is renderpass[1])"),
    ("channel bound twice", lambda d: _mp(d)["renderpass"][0]["inputs"][1].update(channel=0),
     "renderpass[0].inputs[1].channel: channel 0 is already bound by renderpass[0].inputs[0]"),
    ("no image pass", lambda d: _mp(d)["renderpass"].pop(0),
     "renderpass: has no Image pass"),
    ("empty renderpass", lambda d: _mp(d).update(renderpass=[]),
     "renderpass: is empty; a shader has at least an Image pass"),
    ("empty image code", lambda d: _mp(d)["renderpass"][0].update(code=" \n"),
     "renderpass[0].code: is empty (Image pass)"),
    ("buffer input naming no buffer", lambda d: _mp(d)["renderpass"][0]["inputs"][0].update(
        id=7, src="/media/a/x.png"),
     "renderpass[0].inputs[0]: a buffer input whose id (257-260, 4dXGR8 ...) or src "
     "(/media/previz/buffer00.png ...) names no buffer"),
    ("buffer input id an object", lambda d: _mp(d)["renderpass"][0]["inputs"][0].update(
        id={"x": 1}, src=""),
     "renderpass[0].inputs[0]: a buffer input whose id (257-260, 4dXGR8 ...) or src "
     "(/media/previz/buffer00.png ...) names no buffer"),
    ("src a number", lambda d: _mp(d)["renderpass"][1]["inputs"][1].update(src=5),
     "renderpass[1].inputs[1].src: must be a string, not an integer"),
    ("NUL in code", lambda d: _mp(d)["renderpass"][0].update(code="void main\u0000"),
     "renderpass[0].code: contains a NUL character"),
    ("lone surrogate in code", lambda d: _mp(d)["renderpass"][0].update(code="// \ud800\n"),
     "renderpass[0].code: contains an invalid character (a lone UTF-16 surrogate)"),
    ("version", lambda d: _mp(d).update(ver="0.2"),
     "ver: unsupported version '0.2' (this reads \"0.1\")"),
    ("same media, two kinds", lambda d: _mp(d)["renderpass"][0]["inputs"].append(
        {"id": 1, "src": f"/media/a/{TEX}", "ctype": "volume", "channel": 3}),
     f"renderpass[1].inputs[1]: '/media/a/{TEX}' clashes with the media of "
     "renderpass[0].inputs[2]"),  # one file cannot be a texture and a volume
]


@pytest.mark.parametrize("label,mutate,message", HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_json_is_refused_with_one_line_and_nothing_written(tmp_path, label, mutate,
                                                                   message):
    data = fixture("multipass_api")
    mutate(data)
    path = write_json(tmp_path, data)
    dest = tmp_path / "out"
    r = run("import", path, str(dest), "--media", str(MEDIA))
    if message is None:
        assert r.exit_code == 0, r.output
        return
    assert (r.exit_code, r.output) == (1, f"{path}: error: {message}\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]


def test_json_over_16_mib(tmp_path):
    p = tmp_path / "big.json"
    with open(p, "wb") as f:
        f.write(b'{"renderpass": []}')
        f.truncate((16 << 20) + 1)
    r = run("import", str(p), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{p}: error: file is over 16777216 bytes; a shader's "
                                          "JSON is at most 16 MiB\n")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text,message", [
    ('{"Shader": {"ver": "0.1",\n  "renderpass": [}}', ":2:18: error: invalid JSON: Expecting "
                                                       "value"),
    ("[" * 100000 + "]" * 100000, ": error: invalid JSON: nested too deeply"),
    ("42", ": error: expected a shader object, not an integer"),
    ('{"renderpass": [{"channel": ' + "1" * 5000 + "}]}",
     ": error: invalid JSON: an integer of 5000 digits"),
    ("[]", ": error: the list holds no shaders"),
    ("[1]", ": error: [0]: must be a shader object, not an integer"),
    ('{"Shader": "x"}', ": error: Shader: must be an object, not a string"),
    ('{"Shaders": 1, "Results": {}}', ": error: Results: must be a list, not an object"),
])
def test_malformed_json(tmp_path, text, message):
    p = tmp_path / "s.json"
    p.write_text(text, encoding="utf-8")
    r = run("import", str(p), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{p}{message}\n")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["s.json"]


def test_unreadable_json(tmp_path):
    r = run("import", str(tmp_path / "none.json"), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'none.json'}: error: no such file\n")
    (tmp_path / "bad.json").write_bytes(b'{"a": "\xff"}')
    r = run("import", str(tmp_path / "bad.json"), str(tmp_path / "o"))
    assert (r.exit_code, r.output) == (1, f"{tmp_path / 'bad.json'}: error: invalid UTF-8 at "
                                          "byte 7\n")


def test_commands_have_help():
    for cmd in ("import", "export"):
        r = run(cmd, "--help")
        assert r.exit_code == 0 and "Usage: cli " + cmd in r.output



def test_a_failure_while_writing_leaves_nothing_behind(tmp_path, monkeypatch):
    from shadertoy_cli.site import folder as site_folder

    def broken(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(site_folder.shutil, "copyfileobj", broken)
    dest = tmp_path / "o"
    r = run("import", str(FIXTURES / "multipass_api.json"), str(dest), "--media", str(MEDIA))
    assert (r.exit_code, r.output) == (1, f"{dest}: error: cannot write: No space left on "
                                          "device\n")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two renames"])
def test_force_puts_the_old_folder_back_when_the_swap_fails(tmp_path, monkeypatch, exchange):
    from shadertoy_cli.site import folder as site_folder

    dest = tmp_path / "o"
    dest.mkdir()
    (dest / "image.glsl").write_text("keep")
    real = site_folder.os.replace
    calls = []

    def flaky(a, b):
        calls.append((a, b))
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        return real(a, b)

    def failing_exchange(a, b):
        raise OSError(5, "Input/output error")

    if exchange:
        monkeypatch.setattr(site_folder, "_exchange", failing_exchange)
    else:
        monkeypatch.setattr(site_folder, "_exchange", lambda a, b: False)
        monkeypatch.setattr(site_folder.os, "replace", flaky)
    r = run("import", str(FIXTURES / "sound_media.json"), str(dest), "--force")
    assert (r.exit_code, r.output) == (1, f"{dest}: error: cannot write: Input/output error\n")
    assert sorted(p.name for p in dest.iterdir()) == ["image.glsl"]
    assert (dest / "image.glsl").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_import_leaves_out_sound_inputs_the_site_never_binds_with_a_note(tmp_path):
    data = fixture("sound_media")
    snd = next(p for p in shader_of(data)["renderpass"] if p["type"] == "sound")
    snd["inputs"] = [{"id": 33, "src": "/presets/tex00.jpg", "ctype": "keyboard", "channel": 1,
                      "sampler": {"filter": "nearest", "wrap": "clamp", "vflip": "true",
                                  "srgb": "false", "internal": "byte"}}]
    src = write_json(tmp_path, data)
    dest = tmp_path / "out"
    r = run("import", src, str(dest))
    assert r.exit_code == 0, r.output
    i = shader_of(data)["renderpass"].index(snd)
    assert (f"{src}: note: renderpass[{i}].inputs[0]: left out: the Sound pass cannot read the "
            "keyboard: the site renders Sound once") in r.output
    assert "sound" not in tomllib.loads((dest / "shadertoy.toml").read_text(encoding="utf-8"))
