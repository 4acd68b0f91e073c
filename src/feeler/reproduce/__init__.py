"""One module per paper: each runs its experiments and writes tables, figures and a report."""

from feeler.reproduce import giguere2009
from feeler.reproduce.report import Report

__all__ = ["Report", "giguere2009"]
