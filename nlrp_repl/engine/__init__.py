"""The engine: one session's state and the rooms it coordinates (see `session.Session`).

`Session.handle(text) -> Reply` is the whole API; `Reply` and its `Status` live in the domain types.
"""

from nlrp_repl.domain import Reply, Status
from nlrp_repl.engine.session import Session

__all__ = ["Reply", "Session", "Status"]
