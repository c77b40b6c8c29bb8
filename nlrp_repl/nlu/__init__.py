"""The language core: text -> spaCy dependency parse -> Spatial Description Clauses."""

from nlrp_repl.nlu.parser import Parser, Understanding

__all__ = ["Parser", "Understanding"]
