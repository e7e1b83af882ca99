"""axe-core (npm ``axe-core``, pinned in frontend/package.json) run on a page from the tests.

The page's Content-Security-Policy allows no inline script, so axe is not added as a script
tag: its source is evaluated through the DevTools protocol (``page.evaluate``), which the policy
does not govern, and the page itself stays under its real policy.
"""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Page

AXE = Path(__file__).resolve().parents[2] / "frontend" / "node_modules" / "axe-core" / "axe.min.js"
SERIOUS = ("serious", "critical")


def serious_violations(page: Page) -> list[dict]:
    """axe's violations of impact serious or critical on ``page`` as it is now (rule, help, first nodes)."""
    assert AXE.is_file(), f"{AXE} is missing: run `make install` (npm ci installs axe-core)"
    if not page.evaluate("typeof window.axe === 'object'"):
        page.evaluate(AXE.read_text(encoding="utf-8") + "\n;undefined")
    return page.evaluate(
        """async (levels) => {
            const result = await axe.run(document, { resultTypes: ['violations'] });
            return result.violations.filter(v => levels.includes(v.impact)).map(v => ({
                id: v.id, impact: v.impact, help: v.help,
                nodes: v.nodes.slice(0, 4).map(n => n.target.join(' ') + ' — ' + n.failureSummary.split('\\n')[1])}));
        }""",
        list(SERIOUS),
    )
