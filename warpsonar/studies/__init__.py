"""Studies of the solver against exact answers: exact solutions (:mod:`.exact`), error
against run time of tile layouts (:mod:`.accuracy`), the stability suite (:mod:`.stability`)
and absorbing-layer reflection (:mod:`.absorbing`)."""
