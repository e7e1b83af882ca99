"""``babbler bench attack``'s quick subset on a real server: every attack is answered as the threat model
says (docs/security.md), and the student and the host still get in afterwards."""

from __future__ import annotations

from babbler.bench.attack import GROUPS, run_attacks, table

QUICK = ("hosts", "cross-site", "names", "bodies", "messages")


def test_the_quick_attacks_all_hold() -> None:
    assert set(QUICK) <= set(GROUPS)
    outcomes = run_attacks(QUICK)
    failed = [o for o in outcomes if not o.held]
    assert not failed, table(failed)
    attacked = {o.attack for o in outcomes}
    assert any("rebind" in a for a in attacked) and any("largest legal frame" in a for a in attacked)
    assert "after every attack: GET /api/health" in attacked
