"""Real PX4 flight logs: reading a ULog into plain arrays (:mod:`~fwland.logs.ulog`, the only
pyulog importer, lazily), resampling them to detector cycles (:mod:`~fwland.logs.topics`), and
replaying one log through the detector with the comparison against what PX4 logged
(:mod:`~fwland.logs.replay`) and its files (:mod:`~fwland.logs.replay_files`). It may import
fwland.core, fwland.detector and fwland.io.
"""
