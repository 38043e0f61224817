"""Pictures of races (layer 5): the race readout, the plots, the animation, the 3D replay page and its X3D export.

``readout`` is what every picture reads from a results dataset (course, laylines, wind, ranks,
events, colours); ``race``, ``polar`` and ``decision`` draw figures (``figure`` makes and saves
them); ``animate`` writes the track view as GIF/MP4; ``replay`` holds the replay's data schema and
writes its page; ``x3d`` writes the same data as an X3D scene; ``casestudy`` draws the seed's
Figs 6-7 of the case study. Import the submodules directly; this package re-exports nothing.
"""
