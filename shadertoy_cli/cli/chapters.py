"""``shadertoy chapters``: list, show and contact-sheet the tutorial chapters."""

from __future__ import annotations

import click

from shadertoy_cli.cli.base import CONTEXT_SETTINGS, Group, SizeType


# --- chapters -------------------------------------------------------------------------------

@click.group(cls=Group, invoke_without_command=True, context_settings=CONTEXT_SETTINGS)
@click.pass_context
def chapters(ctx: click.Context) -> None:
    """List the tutorial chapters (number, slug, title)."""
    if ctx.invoked_subcommand is None:
        from shadertoy_cli.chapters import require_chapters

        for ch in require_chapters():
            click.echo(f"{ch.number}  {ch.slug:<20} {ch.title}")


@chapters.command("show", context_settings=CONTEXT_SETTINGS)
@click.argument("name")
def chapters_show(name: str) -> None:
    """Print a chapter's image.glsl, ready to paste into the site's Image tab."""
    from shadertoy_cli.shader import load_shader

    click.echo(load_shader(name).image.code, nl=False)


@chapters.command("sheet", context_settings=CONTEXT_SETTINGS)
@click.option("-o", "--output", default="out/contact-sheet.png", show_default=True,
              help="The PNG or JPEG to write.")
@click.option("--size", type=SizeType(), default="320x180", show_default=True,
              help="Size of each still.")
@click.option("--columns", type=click.IntRange(1, 12), default=4, show_default=True,
              help="Stills per row.")
def chapters_sheet(output: str, size: tuple[int, int], columns: int) -> None:
    """Render a contact sheet: every chapter's still in a labelled grid, as one PNG."""
    from shadertoy_cli import gallery

    click.echo(gallery.contact_sheet(output, size=size, columns=columns))
