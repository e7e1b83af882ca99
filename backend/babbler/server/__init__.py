"""The web server: FastAPI app, REST routes and WebSocket sessions.

- :mod:`.app` — :func:`create_app`: lifespan (the store opens on start-up, every live robot is
  checkpointed and the store closed on shutdown), routers, security headers, the built page at ``/``;
- :mod:`.settings` — :class:`Settings` (``BABBLER_*`` variables), limits included;
- :mod:`.failures` — the error family's HTTP statuses, socket error codes and close codes (one table each);
- :mod:`.access` — robot tokens (hashed), the host token, what a loopback server relaxes;
- :mod:`.protocol` — the WebSocket protocol (pydantic models, binary audio frames, JSON Schema);
- :mod:`.ws` — ``/ws/robots/{id}`` and ``/ws/host``: origin, room, hello, token, flood control,
  size limit, validation;
- :mod:`.live` — one :class:`~.live.LiveSession` per connected robot: real-time ticks, teachers,
  rewards, undo, checkpoints, restore by replay, resuming after a drop;
- :mod:`.board` — the host view: every robot with its curve;
- :mod:`.metrics` — tick and reward timings, limits hit, refusals (logger ``babbler.server``);
- :mod:`.security` — security headers, tokens kept out of the access log;
- :mod:`.routes` — REST: access, robots and brain files, sessions and history, gallery, vowels, host;
- :mod:`.models`, :mod:`.deps` — REST shapes and route dependencies (access checks included).
"""
