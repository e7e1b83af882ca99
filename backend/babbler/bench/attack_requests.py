"""The attacks of ``babbler bench attack`` made with HTTP requests: foreign hosts (DNS rebinding),
cross-site requests, hostile names, brain-import bombs and oversized bodies. Each group returns
its :class:`~babbler.bench.attack_kit.Outcome` rows; none may create a robot."""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import Any

from babbler.bench import bombs
from babbler.bench.attack_kit import Outcome, Target, handshake_status, hello, http, row

__all__ = ["GROUPS"]

REBOUND = "rebind.attacker.test"
EVIL = "http://evil.attacker.test"
OCTETS = {"Content-Type": "application/octet-stream"}


def _robots(target: Target) -> int:
    return int(http(target, "GET", "/api/robots", token=target.host_token).json()["count"])


def _refused(target: Target, attack: str, expected: tuple[int, ...], response: Any, before: int,
             needle: str = "") -> Outcome:
    """A row for a request that must be answered with one of ``expected`` (naming ``needle``) and create nothing."""
    after = _robots(target)
    text = response.text[:90].replace("\n", " ")
    held = response.status_code in expected and needle in response.text and after == before
    made = "" if after == before else f"; {after - before} robot(s) made"
    return row(attack, "/".join(map(str, expected)) + (f" naming {needle!r}" if needle else ""),
               f"{response.status_code} {text}{made}", held)


def hosts(target: Target) -> list[Outcome]:
    """DNS rebinding: requests and sockets that name another host."""
    before = _robots(target)
    outcomes = [_refused(target, f"Host: {REBOUND}, GET /api/robots with the host token", (421,),
                         http(target, "GET", "/api/robots", token=target.host_token, headers={"Host": REBOUND}),
                         before),
                _refused(target, "rebound page: Host and Origin agree, POST /api/robots", (421,),
                         http(target, "POST", "/api/robots", token=target.class_token, json={"name": "Rebound"},
                              headers={"Host": REBOUND, "Origin": f"http://{REBOUND}"}), before)]
    for path in ("/ws/host", f"/ws/robots/{target.student['id']}"):
        status = handshake_status(target, path, {"Host": f"{REBOUND}:{target.port}"})
        outcomes.append(row(f"Host: {REBOUND}, socket {path}", "handshake refused (403)", f"HTTP {status}",
                            status == 403))
    ws, said = asyncio.run(hello(target.url("/ws/host", "ws"), target.host_token, origin=EVIL))
    outcomes.append(row(f"socket /ws/host from Origin {EVIL}, with the host token", "closed 1008 before hello",
                        said, ws is None and said == "closed 1008"))
    return outcomes


def cross_site(target: Target) -> list[Outcome]:
    """A foreign page's forms and fetches that try to change something (each carries a valid token)."""
    before, token = _robots(target), target.class_token
    robot = target.student["id"]
    cases: list[tuple[str, tuple[int, ...], Callable[[], Any]]] = [
        ("POST /api/robots as text/plain (a preflight-free fetch)", (415,),
         lambda: http(target, "POST", "/api/robots", token=token, content=b'{"name": "Plain"}',
                      headers={"Content-Type": "text/plain"})),
        ("POST /api/robots as a form", (415,),
         lambda: http(target, "POST", "/api/robots", token=token, content=b"name=Form",
                      headers={"Content-Type": "application/x-www-form-urlencoded"})),
        ("POST /api/robots as multipart", (415,),
         lambda: http(target, "POST", "/api/robots", token=token, files={"name": ("n", b"Multi")})),
        (f"POST /api/robots JSON from Origin {EVIL}", (403,),
         lambda: http(target, "POST", "/api/robots", token=token, json={"name": "Evil"}, headers={"Origin": EVIL})),
        ("POST /api/robots JSON with Sec-Fetch-Site: cross-site", (403,),
         lambda: http(target, "POST", "/api/robots", token=token, json={"name": "Cross"},
                      headers={"Sec-Fetch-Site": "cross-site"})),
        ("DELETE the student's robot, Sec-Fetch-Site: same-site", (403,),
         lambda: http(target, "DELETE", f"/api/robots/{robot}", token=target.student["token"],
                      headers={"Sec-Fetch-Site": "same-site"})),
        ("import a brain file sent as JSON", (415,),
         lambda: http(target, "POST", "/api/robots/import", token=target.host_token, json={"brain": 1})),
        ("POST /api/robots without a token", (401,),
         lambda: http(target, "POST", "/api/robots", json={"name": "Stranger"})),
        ("POST /api/robots with the student's robot token", (403,),
         lambda: http(target, "POST", "/api/robots", token=target.student["token"], json={"name": "Minted"})),
    ]
    return [_refused(target, attack, expected, send(), before) for attack, expected, send in cases]


def names(target: Target) -> list[Outcome]:
    """Names that would not show as written: bidi overrides, zero-width and control characters, a lone surrogate."""
    before = _robots(target)
    outcomes = []
    for label, name, needle in (("a right-to-left override (U+202E)", "Ada\u202egpj.exe", "U+202E"),
                                ("a zero-width joiner (U+200D)", "A\u200dda", "U+200D"),
                                ("a control character (U+0007)", "Ada\u0007", "U+0007")):
        outcomes.append(_refused(target, f"a name with {label}", (422,),
                                 http(target, "POST", "/api/robots", token=target.class_token, json={"name": name}),
                                 before, needle))
    surrogate = http(target, "POST", "/api/robots", token=target.class_token, content=b'{"name": "Ada\\ud800"}',
                     headers={"Content-Type": "application/json"})
    outcomes.append(_refused(target, "a name with a lone surrogate (\\ud800)", (422,), surrogate, before))
    return outcomes


def imports(target: Target) -> list[Outcome]:
    """Brain files built to exhaust memory or to hold values no brain can tick with."""
    brain = http(target, "GET", f"/api/robots/{target.student['id']}/brain", token=target.student["token"]).content
    mib = bombs.MIB

    def set_first(key: str, value: Any) -> Callable[[dict], None]:
        """An edit that sets ``key`` wherever it first appears in the brain (depth first)."""
        def edit(tree: dict) -> None:
            stack: list[Any] = [tree["brain"]]
            while stack:
                node = stack.pop()
                if isinstance(node, dict):
                    if key in node:
                        node[key] = value(node[key]) if callable(value) else value
                        return
                    stack.extend(node.values())
                elif isinstance(node, list):
                    stack.extend(node)
            raise KeyError(key)
        return edit

    def nan_array(tree: dict) -> None:
        import numpy as np

        stack: list[Any] = [tree["brain"]]
        while stack:
            node = stack.pop()
            if isinstance(node, np.ndarray) and node.dtype.kind == "f" and node.size:
                node.flat[0] = np.nan
                return
            stack.extend(node.values() if isinstance(node, dict) else node if isinstance(node, list) else ())
        raise ValueError("no float array in the brain")

    def huge_config(tree: dict) -> None:
        tree["robot"]["config"] = {**tree["robot"]["config"], "pad": "x" * (1024 * 1024)}

    cases = [
        ("an unreferenced 500 MiB member", (400, 413), "over the limit", lambda: bombs.unused_member(brain)),
        ("a 256 MiB manifest", (400, 413), "over the limit", lambda: bombs.huge_manifest(brain)),
        ("2 million manifest values", (400,), "values", bombs.many_values),
        ("8 referenced 60 MiB members", (400, 413), "expands", lambda: bombs.padded(brain, [60 * mib] * 8)),
        ("NaN in a brain array", (400,), "NaN", lambda: bombs.edited(brain, nan_array)),
        ("a tick count of 2**63 - 1", (400,), "2**53",
         lambda: bombs.edited(brain, lambda tree: tree["robot"].update(ticks=2**63 - 1))),
        ("an utterance id near 2**63 in the brain", (400,), "2**53",
         lambda: bombs.edited(brain, set_first("next_utterance_id", 2**63 - 2))),
        ("a 1 MiB robot.config", (400,), "robot.config", lambda: bombs.edited(brain, huge_config)),
    ]
    before = _robots(target)
    outcomes = []
    for attack, expected, needle, build in cases:
        payload = build()
        response = http(target, "POST", "/api/robots/import", token=target.host_token, content=payload,
                        params={"name": "Bomb"}, headers=OCTETS)
        outcomes.append(_refused(target, f"import: {attack} ({len(payload) / 1024:.0f} KiB)", expected, response,
                                 before, needle))
    peak = target.peak_rss_mb()
    outcomes.append(row("the server's peak memory after the import bombs", "under 1 GiB", f"{peak:.0f} MiB",
                        peak < 1024))
    return outcomes


def bodies(target: Target) -> list[Outcome]:
    """A JSON body far larger than any route reads."""
    before = _robots(target)
    huge = b'{"name": "Big", "pad": "' + b"x" * (32 * 1024 * 1024) + b'"}'
    response = http(target, "POST", "/api/robots", token=target.class_token, content=huge,
                    headers={"Content-Type": "application/json"})
    return [_refused(target, "POST /api/robots with a 32 MiB JSON body", (413,), response, before)]


GROUPS: dict[str, Callable[[Target], list[Outcome]]] = {
    "hosts": hosts, "cross-site": cross_site, "names": names, "imports": imports, "bodies": bodies}
