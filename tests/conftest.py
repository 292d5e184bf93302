"""Shared pytest configuration."""

import signal

from hypothesis import settings

settings.register_profile("ci", max_examples=100, deadline=None, derandomize=True)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile("ci")

# A shell job started in the background (as CI may start us) inherits SIGINT = SIG_IGN, and an
# ignored signal stays ignored across exec: the Ctrl-C tests' child processes would then never
# see a KeyboardInterrupt. Restore Python's handler here, so children start with SIG_DFL, as
# under a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
