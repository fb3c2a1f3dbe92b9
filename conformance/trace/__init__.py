"""Real programs traced with apitrace: build and trace them (``programs``), read a trace's calls as call streams
split into frames (``dump``), the frames' images replayed by glretrace (``frames``), what ``litmus trace`` is
given (``inputs``), and each frame's draws as the oracle's state machine sees them, with the calls that set
their state (``draws``).

The programs run on Mesa's llvmpipe through GLX under Xvfb (no display needed); the tools are apitrace,
xvfb-run and gcc with freeglut (``.ci/setup`` installs them)."""
