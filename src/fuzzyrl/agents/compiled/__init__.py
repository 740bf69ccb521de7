"""The learners' compiled (Numba) code: :mod:`.tabular` (the TD learners' selection, updates
and world loop), :mod:`.dyna` (Dyna-Q/Dyna-Q+ model and planning), :mod:`.fql` (Fuzzy
Q-learning over the robot worlds) and :mod:`.automata` (learning automata over many seeds)."""
