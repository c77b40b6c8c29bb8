"""nlrp_repl: a terminal teaching console for Natural Language Robot Programming."""

__version__ = "0.1.0"
