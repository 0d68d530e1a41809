"""Built-in transcriptions (the ``cimp.transcriptions`` entry-point group):
``backward_euler`` (:mod:`cimp.transcriptions.backward_euler`)."""
