"""Files the library writes and reads back, all treated as untrusted on the way in: the save
format (:mod:`.savefile`), the checks every loaded entry goes through (:mod:`.loadcheck`),
learners' save/load (:mod:`.learners`), run checkpoints (:mod:`.checkpoint`,
:mod:`.gym_checkpoint`), JSON results (:mod:`.store`) and link-refusing file writes
(:mod:`.safefs`)."""
