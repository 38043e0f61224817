"""Files in and out of layline: polar tables, exported tracks, instrument streams and weather.

``layline.io.polars`` reads and writes the polar files sailors exchange (the ``TWA\\TWS`` grid in
its qtVlm/OpenCPN/ORC-CSV dialects, Expedition ``.txt``, ORC certificate JSON) and compares polars.
``layline.io.tracks`` holds the Track record and turns course-frame tracks into GPX, KML and CZML
around a geographic origin, ``layline.io.nmea`` into an NMEA 0183 stream; ``layline.io.export``
reads tracks out of results datasets and writes any format (it imports ``tracks`` and ``nmea``,
never the other way round). ``layline.io.weather`` reads
and writes wind files. Import the submodules directly; this package re-exports nothing.
"""
