"""The one thing pyproject.toml cannot say: the chapters ship as ``shadertoy_cli/_chapters``.

The repository's top-level ``chapters/`` is their one source; ``package_dir`` maps it onto the
package ``shadertoy_cli._chapters`` (its files are package data, pyproject.toml's
``[tool.setuptools.package-data]``), so wheels built from the repository or from an sdist carry
them, and nothing is copied into the package folder. ``shadertoy_cli.preview.static`` (the
preview page's files) is named too. Every other package is found as usual.
"""

from setuptools import find_packages, setup

setup(
    # preview/static is a folder of data (the page's HTML, JS, CSS) that Python can import as a
    # namespace package: named here, setuptools packs it without warning that it is ambiguous
    packages=find_packages(include=["shadertoy_cli", "shadertoy_cli.*"])
    + ["shadertoy_cli._chapters", "shadertoy_cli.preview.static"],
    package_dir={"shadertoy_cli._chapters": "chapters"},
)
