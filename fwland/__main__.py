"""``python -m fwland`` is the same as the ``fwland`` command."""

from fwland.cli import main

if __name__ == "__main__":
    main()
