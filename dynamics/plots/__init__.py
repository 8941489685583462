"""Figures: the paper's Figs. 2-8 and the Table 1 bounds figure."""
