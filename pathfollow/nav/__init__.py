"""nav layer."""
