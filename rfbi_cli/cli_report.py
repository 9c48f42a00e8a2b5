"""CLI commands for pictures and the paper's reproduction (``rfbi plot``, ``rfbi report``)."""
