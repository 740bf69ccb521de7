"""The compiled Simple Soccer engine: the one implementation of the match.

:mod:`.layout` (the match's arrays, the kernels' handle, PCG64 inside the kernels),
:mod:`.physics` (ball and player motion), :mod:`.tactics` (passes, shots, support spots, the
motion phase), :mod:`.fsm` (the tick: team, keeper and field-player state machines, messages,
decisions) and :mod:`.match` (headless matches: ``simulate``, ``simulate_batch``).
:class:`~fuzzyrl.envs.soccer.game.SoccerGame` is the readable face over them.
"""
