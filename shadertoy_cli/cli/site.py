"""``shadertoy import`` and ``shadertoy export``: the site's JSON to a shader folder and back.

Thin: each command calls one function of :mod:`shadertoy_cli.site.json_io`; its errors
(``ShadertoyError`` subclasses) are turned into one line and an exit code by the CLI group.
"""

from __future__ import annotations

import click

from shadertoy_cli.cli.base import CONTEXT_SETTINGS


@click.command("import", context_settings=CONTEXT_SETTINGS)
@click.argument("json_file", metavar="SHADER.json")
@click.argument("folder", metavar="DIR")
@click.option("--media", "media_dir", metavar="DIR",
              help="Folder holding the shader's media files (/media/a/<file> on the site), "
                   "looked up as DIR/<file>, DIR/a/<file> or DIR/<hash>/<file>.")
@click.option("--force", is_flag=True, help="Replace DIR if it exists and is not empty.")
@click.option("--id", "shader_id", metavar="ID",
              help="Which shader to import when SHADER.json holds a list of them.")
def import_cmd(json_file: str, folder: str, media_dir: str | None, force: bool,
               shader_id: str | None) -> None:
    """Turn the site's JSON (an API response or export) into a shader folder DIR."""
    from shadertoy_cli.site.json_io import import_json

    result = import_json(json_file, folder, media_dir=media_dir, force=force,
                         shader_id=shader_id)
    for note in result.notes:
        click.echo(note, err=True)
    click.echo(str(folder))  # what was written, on stdout as `render` does

@click.command("export", context_settings=CONTEXT_SETTINGS)
@click.argument("folder", metavar="DIR")
@click.option("-o", "--output", required=True, metavar="SHADER.json",
              help="The JSON file to write (in the shape of the site's API); - for standard "
                   "output.")
def export_cmd(folder: str, output: str) -> None:
    """Turn the shader folder DIR back into the site's JSON."""
    from shadertoy_cli.site.json_io import export_folder, export_json

    if output == "-":  # the JSON itself on stdout, as `import -` reads it from stdin
        click.echo(export_json(folder), nl=False)
        return
    click.echo(str(export_folder(folder, output)))
