"""What the report folders of one built unit or one bench log share (``characterize``,
``rates``, ``accept``): their page templates (``templates/``, every page styled by
``style.css``), the time a page is stamped with, and the manifest that names the package, its
version, the time and the files beside it."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from ..io.output_paths import MANIFEST, PACKAGE
from ..io.strict_json import dumps
from ..version import __version__


def render(template: str, **values) -> str:
    """The page ``template`` (a file of ``templates/``) rendered with ``values`` (user text
    escaped) and the tool's version."""
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("gfimu_design.reporting", "templates"),
                             autoescape=True)
    return env.get_template(template).render(version=__version__, created=created(), **values)


def created() -> str:
    """The time a page says it was made (UTC, to the minute)."""
    return datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")


def write_manifest(folder: Path, record: dict, files: list[str]) -> None:
    """``manifest.json`` into ``folder``: the package, its version, the time, ``record``
    (what the report is of) and the ``files`` beside it."""
    manifest = {"package": PACKAGE, "version": __version__,
                "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
                **record, "files": files}
    (folder / MANIFEST).write_text(dumps(manifest, indent=2, default=str), encoding="utf-8")
