"""Real PX4 flight logs: reading a ULog into plain arrays (:mod:`~fwland.logs.ulog`, the only
pyulog importer, lazily), resampling them to detector cycles (:mod:`~fwland.logs.topics`), and
replaying one log through the detector (:mod:`~fwland.logs.replay`), compared with what PX4
logged (:mod:`~fwland.logs.replay_compare`: matched transitions, their causes, what-if grid rows),
printed and written to files (:mod:`~fwland.logs.replay_files`). It may import fwland.core,
fwland.detector and fwland.io.
"""
