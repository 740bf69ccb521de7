"""How a learner meets its env: the interaction loop and its chunks (:mod:`.interaction`,
:mod:`.progress`), callbacks, logging (:mod:`.log`, :mod:`.tensorboard`), the agents'
random streams and seeds (:mod:`.streams`, :mod:`.seeding`) and many seeds at once
(:mod:`.batch`)."""
