"""rfbi: seismic response of rotating machines in (base-isolated) buildings."""

__version__ = "0.1.0"
