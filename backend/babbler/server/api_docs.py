"""``/docs``: the API reference as one static page, rendered here from the OpenAPI schema.

The page is served from the same origin as the tokens, so it runs no script at all (and loads
nothing from elsewhere: no CDN, nothing to pin with subresource integrity); it gets the page's
own Content-Security-Policy. Each route shows its method, path, summary, description,
parameters and answers; the full schema is ``/openapi.json``.
"""

from __future__ import annotations

from html import escape
from typing import Any

__all__ = ["render_docs"]

_METHODS = ("get", "post", "put", "patch", "delete")
_STYLE = ("body{font:15px/1.5 system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;color:#222}"
          "h2{margin-top:2.2rem;border-bottom:1px solid #ccc}code{background:#f3f3f3;padding:0 .25em}"
          ".route{margin:1.2rem 0}.method{font-weight:700;text-transform:uppercase;margin-right:.5em}"
          "pre{white-space:pre-wrap;margin:.3rem 0}ul{margin:.2rem 0}")


def render_docs(schema: dict[str, Any]) -> str:
    """The HTML page documenting ``schema`` (an OpenAPI 3 document), every text escaped."""
    info = schema.get("info", {})
    sections: dict[str, list[str]] = {}
    for path, item in schema.get("paths", {}).items():
        for method in _METHODS:
            operation = item.get(method)
            if operation is not None:
                tag = (operation.get("tags") or ["other"])[0]
                sections.setdefault(tag, []).append(_route(method, path, operation))
    body = "".join(f"<h2>{escape(tag)}</h2>{''.join(routes)}" for tag, routes in sections.items())
    title = escape(f"{info.get('title', 'API')} {info.get('version', '')}".strip())
    return (f"<!doctype html><html lang=en><meta charset=utf-8><title>{title}</title><style>{_STYLE}</style>"
            f"<h1>{title}</h1><pre>{escape(info.get('description', ''))}</pre>"
            f"<p>The machine-readable schema: <a href=/openapi.json>/openapi.json</a>.</p>{body}</html>")


def _route(method: str, path: str, operation: dict[str, Any]) -> str:
    parameters = "".join(
        f"<li><code>{escape(p.get('name', ''))}</code> ({escape(p.get('in', ''))}"
        f"{', required' if p.get('required') else ''}) {escape(p.get('description', ''))}</li>"
        for p in operation.get("parameters", []))
    answers = "".join(f"<li><code>{escape(str(code))}</code> {escape(answer.get('description', ''))}</li>"
                      for code, answer in operation.get("responses", {}).items())
    return (f"<div class=route><div><span class=method>{escape(method)}</span><code>{escape(path)}</code> "
            f"{escape(operation.get('summary', ''))}</div><pre>{escape(operation.get('description', ''))}</pre>"
            + (f"<div>Parameters:<ul>{parameters}</ul></div>" if parameters else "")
            + (f"<div>Answers:<ul>{answers}</ul></div>" if answers else "") + "</div>")
