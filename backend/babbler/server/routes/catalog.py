"""``GET /api/catalog``: the names a page offers (learners, teachers, voices, vowels) and the limits, public."""

from __future__ import annotations

from fastapi import APIRouter

from babbler import learners
from babbler.mouth.voices import VOICE_NAMES
from babbler.mouth.vowels import VOWEL_KEYS, get_vowel
from babbler.server.deps import SettingsDep
from babbler.server.models import Catalog, VowelPublic
from babbler.server.protocol import TEACHER_MODES
from babbler.server.routes.access import limits_public

router = APIRouter(prefix="/api", tags=["catalog"])


@router.get("/catalog")
def catalog(settings: SettingsDep) -> Catalog:
    """Every list of names the page shows, each read from the registry that owns it.

    The page builds its menus from this answer instead of keeping copies: a learner added to
    ``babbler.learners`` appears in the robot form without a change to the page.
    """
    vowels = [get_vowel(key) for key in VOWEL_KEYS]
    return Catalog(
        learners=list(learners.names()), teachers=list(TEACHER_MODES), voices=list(VOICE_NAMES),
        vowels=[VowelPublic(key=v.key, ipa=v.ipa, keyword=v.keyword, core=v.core) for v in vowels],
        limits=limits_public(settings),
    )
