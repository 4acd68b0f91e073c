"""One module per paper: each runs its experiments and writes tables, figures and a report.

``feeler.reproduce.giguere2009`` — the rod sensor (Giguère & Dudek, ICRA 2009).
``feeler.reproduce.crunchbot2011`` — the whiskered robot (CrunchBot, TAROS 2011), first part.
"""

from feeler.reproduce.report import Report

__all__ = ["Report"]
