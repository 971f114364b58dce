"""Griffe extension of the documentation site: the docstrings' Sphinx roles
(``:func:`flutter```, ``:class:`~aerojax.Wing```, ``:mod:`aerojax.linear.pk```, ...) as
links of the API reference.

Each role becomes an optional cross-reference of mkdocs-autorefs: a link where the target is
documented on the site, inline code where it is not (a private helper, a module outside the
reference). A target is resolved in the scope of the docstring's object (its module's
imports), and a public name of :mod:`aerojax` (``aerojax.Wing``) to the module that defines
it (``aerojax.model.wing.Wing``).
"""

from __future__ import annotations

import html
import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|mod|data|attr|meth|exc|obj|const):`(?P<text>[^`]+)`")


def _public_modules() -> dict[str, str]:
    """``{name: module}`` for the public names of :mod:`aerojax` (its lazy table)."""
    import aerojax

    return {name: f"aerojax.{module}" for name, module in aerojax._MODULE_OF.items()} | {
        "PrecisionError": "aerojax.core.precision",
        "compiler_options": "aerojax.core.compile",
    }


class SphinxRoles(griffe.Extension):
    """Rewrite the Sphinx roles of every docstring of the package (see the module)."""

    def __init__(self) -> None:
        self.public = _public_modules()

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        self._walk(pkg, pkg)

    def _walk(self, obj, pkg) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(
                lambda m: self._replace(m["text"], obj, pkg), obj.docstring.value
            )
        for member in obj.members.values():
            if not member.is_alias:
                self._walk(member, pkg)

    def _replace(self, text: str, obj, pkg) -> str:
        text = text.strip()
        if m := re.fullmatch(r"(?P<title>.+?)\s*<(?P<target>[^>]+)>", text):
            title, target = m["title"], m["target"].strip()
        else:
            target = text.lstrip("~")
            title = target.rsplit(".", 1)[-1] if text.startswith("~") else target
        code = f"<code>{html.escape(title)}</code>"
        identifier = self._resolve(target.rstrip("()"), obj, pkg)
        if identifier is None:
            return code
        return f'<autoref identifier="{html.escape(identifier)}" optional>{code}</autoref>'

    def _resolve(self, target: str, obj, pkg) -> str | None:
        parts = target.split(".")
        if parts[0] == "aerojax" and len(parts) > 1 and parts[1] in self.public:
            return ".".join([self.public[parts[1]], *parts[1:]])
        if parts[0] == "aerojax":
            return target
        scope = obj if obj.is_module or obj.is_class else obj.parent
        try:
            head = scope.resolve(parts[0])
        except (griffe.NameResolutionError, AttributeError, KeyError):
            return self._resolve(f"aerojax.{target}", obj, pkg) if parts[0] in self.public else None
        if head.split(".")[:2] == ["aerojax", parts[0]] and parts[0] in self.public:
            head = f"{self.public[parts[0]]}.{parts[0]}"
        return ".".join([head, *parts[1:]])
