"""MkDocs hooks of the manual (``hooks:`` in mkdocs.yml); nothing they write is committed.

- The case-file reference: a page holding the line ``<!-- case-reference -->`` gets the table
  of :func:`monorail_exu.config.reference.case_reference_table` in its place, written from the
  schema at build time; the ``docs/`` pages its descriptions name become links.
- The README's sections the manual shows too (a line ``<!-- readme: Title -->`` gets the
  README's ``## Title`` section, its links into ``docs/`` made relative to the page): the
  architecture and the speed figures have one home, the README.
- The repository's committed figures the pages show (:data:`FIGURES`), added to the site.
- The docstrings' Sphinx roles (``:func:`x```) dropped from the rendered API reference.
- The gallery's scraper of the Figures the toolkit's ``plot_*`` functions return
  (:class:`FigureScraper`, named ``monorail_docs_figures`` in mkdocs.yml).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

MARKER = "<!-- case-reference -->"
ROOT = Path(__file__).resolve().parents[1]
#: Committed figures of the repository the manual shows, under their place in the site.
FIGURES = {"assets/fig14.png": ROOT / "results" / "paper" / "fig14.png",
           "assets/curve_tyre_forces.png": ROOT / "results" / "curve_speed" / "plots" / "curve_tyre_forces.png",
           "assets/guideway_speed.png": ROOT / "results" / "guideway_speed" / "plots" / "guideway_speed.png"}


def on_files(files, config):
    from mkdocs.structure.files import File

    for uri, path in FIGURES.items():
        files.append(File.generated(config, uri, abs_src_path=str(path)))
    return files


README_SECTION = re.compile(r"^<!-- readme: (.+?) -->$", re.M)


def readme_section(title: str, depth: int) -> str:
    """The README's ``## title`` section (to the next ``## ``), for a page ``depth`` folders below docs/."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    match = re.search(rf"^## {re.escape(title)}\n.*?(?=^## |\Z)", text, flags=re.M | re.S)
    if match is None:
        raise ValueError(f"README.md has no section '## {title}'")
    return re.sub(r"\]\(docs/", "](" + "../" * depth, match.group(0))


def on_page_markdown(markdown, page, config, files):
    depth = page.file.src_uri.count("/")
    markdown = README_SECTION.sub(lambda m: readme_section(m.group(1), depth), markdown)
    if MARKER not in markdown:
        return markdown
    from monorail_exu.config.reference import case_reference_table

    table = case_reference_table()
    table = re.sub(r"`docs/([a-z0-9_-]+\.md)`", lambda m: f"[`docs/{m.group(1)}`]({'../' * depth}{m.group(1)})", table)
    up = "../" * depth
    table = table.replace("**Curves**", f"[Curves]({up}theory/curves.md#curves)")
    table = table.replace("**Varying speed**", f"[Varying speed]({up}theory/curves.md#varying-speed)")
    return markdown.replace(MARKER, table)


# -- the docstrings' cross-reference roles -----------------------------------------------------
#: ``:func:`name``` and its kin, as the numpy docstrings write them (Sphinx roles), rendered by
#: mkdocstrings as the role's text before the code: the role is dropped, ``~a.b.c`` shows ``c``.
ROLE = re.compile(r":(?:func|class|meth|mod|data|attr|exc|obj):<code>(~?)([^<]*)</code>")


def _role(match):
    name = match.group(2)
    return f"<code>{name.rsplit('.', 1)[-1] if match.group(1) else name}</code>"


def on_page_content(html, page, config, files):
    return ROLE.sub(_role, html)


# -- the gallery's figures -------------------------------------------------------------------
class FigureScraper:
    """Scrape the matplotlib Figures an example holds in its variables.

    The toolkit's ``plot_*`` functions return a :class:`matplotlib.figure.Figure` without
    pyplot state (they never show), which the gallery's own matplotlib scraper, reading pyplot's
    figure list, does not see; this one saves each new Figure the example's globals hold.
    """

    def __init__(self):
        self.done: list = []

    def __call__(self, block, script):
        from matplotlib.figure import Figure
        from mkdocs_gallery.scrapers import figure_md_or_html

        paths = []
        for value in list(script.run_vars.example_globals.values()):
            if isinstance(value, Figure) and value.canvas.manager is None and not any(value is f for f in self.done):
                self.done.append(value)
                path = next(script.run_vars.image_path_iterator)
                value.savefig(path, dpi=80)
                paths.append(path)
        return figure_md_or_html(paths, script) if paths else ""

    def __repr__(self):
        return "FigureScraper()"


def _get_sg_image_scraper():
    return FigureScraper()


# the gallery finds a scraper by module name (``image_scrapers`` in mkdocs.yml): this module's
if __name__ in sys.modules:
    sys.modules.setdefault("monorail_docs_figures", sys.modules[__name__])
