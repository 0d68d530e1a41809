"""Built-in transcriptions."""
