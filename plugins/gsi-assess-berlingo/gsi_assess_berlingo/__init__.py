"""Example vehicle plugin: the study's Citroen Berlingo LX 625 L1, 1.6 HDi 90 hp.

The specification is the study's Table 2. The study does not publish its fuel
map, so this plugin's map is SYNTHETIC: a Willans-type engine model
(:mod:`gsi_assess_berlingo.engine`) built from published engine data, fitted
with one quadratic surface per gear exactly as the study parameterised its
measurements. See README.md in this folder.
"""

__version__ = "0.1.0"
