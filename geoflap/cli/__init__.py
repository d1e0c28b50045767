"""The ``geoflap`` command line; the entry point is :func:`geoflap.cli.main.main`."""
