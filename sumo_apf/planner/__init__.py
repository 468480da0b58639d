"""Path planners: the paper's improved APF (:mod:`.improved_apf`) and the classic APF baseline
(:mod:`.classic_apf`); both ``plan(snapshot) -> Plan`` (:mod:`.plan`)."""
