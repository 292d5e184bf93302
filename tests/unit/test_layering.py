"""The pure core never imports jsbsim or the CLI library (DESIGN: imports flow one way)."""

import subprocess
import sys

PURE_CORE = [
    "fwland.core.trace",
    "fwland.detector.inputs",
    "fwland.sensing.sensors",
    "fwland.sensing.estimation",
    "fwland.sensing.cycles",
    "fwland.core.params",
    "fwland.core.profiles",
    "fwland.detector.hysteresis",
    "fwland.detector.fixedwing",
    "fwland.detector.vectorized",
    "fwland.detector.commander",
    "fwland.detector.launch",
    "fwland.metrics.per_run",
    "fwland.core.seeding",
    "fwland.sim.airframes",
    "fwland.sim.scenarios",
]


def test_pure_core_does_not_import_jsbsim_or_click() -> None:
    code = (
        "import sys, importlib\n"
        f"for m in {PURE_CORE!r}:\n"
        "    importlib.import_module(m)\n"
        "bad = [m for m in ('jsbsim', 'click', 'matplotlib', 'tqdm') if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"pure core imported: {out.stdout.strip()}"
