"""The race log's vocabulary: event kinds, boat status codes and decision codes, shared by crew, kernel and results.

Layer 0 (DESIGN §1): the navigator logs manoeuvres with these codes, the kernel logs starts, roundings,
finishes and failures and sets a boat's status, the driver asks a Python policy about a decision code,
and the results dataset names all of them. Codes are small integers so that compiled code can carry them;
the names are what files and tables show.
"""

# event kinds of the race log (the navigator logs tacks, gybes, laylines, shifts, recoveries and
# aborted manoeuvres; the kernel the start, roundings, finish, failures and decisions)
EV_START, EV_ROUNDING, EV_TACK, EV_GYBE, EV_LAYLINE, EV_SHIFT, EV_FINISH = 0, 1, 2, 3, 4, 5, 6
EV_CAPSIZE, EV_DIVERGED, EV_OUT_OF_TIME, EV_DECISION, EV_RECOVERED, EV_ABORTED = 7, 8, 9, 10, 11, 12
EV_DIRTY_AIR = 13  # the navigator finds its wind lost to other boats' wakes past its threshold
EV_INCIDENT = 14  # the kernel judged a breach or a contact this boat is at fault for (value: the rule code)
EV_PENALTY = 15  # the crew begins its penalty turns (value: degrees to turn)
EV_PENALTY_DONE = 16  # ... and has made them
EV_KEEP_CLEAR = 17  # the crew acts to keep clear (value: 1 bears away, 2 heads up, 3 tacks, 14 acts under rule 14)
EV_PENALTY_PAUSED = 18  # the crew breaks off its penalty turns to keep clear (value: degrees turned so far)
EVENT_NAMES = ("start", "rounding", "tack", "gybe", "layline", "shift", "finish", "capsize", "diverged",
               "out_of_time", "decision", "recovered", "aborted", "dirty_air", "incident", "penalty", "penalty_done",
               "keep_clear", "penalty_paused")

# boat status (DESIGN rule 7: a boat that fails is frozen with its status, the others sail on)
ST_RACING, ST_FINISHED, ST_CAPSIZED, ST_DIVERGED, ST_OUT_OF_TIME = range(5)
STATUS_NAMES = ("racing", "finished", "capsized", "diverged", "out_of_time")

# decision events a Python policy is asked about (DESIGN rule 9), and their names in the policy interface
DEC_NONE, DEC_HEADER, DEC_LAYLINE, DEC_LEG, DEC_CLEAR_AIR, DEC_CROSSING = 0, 1, 2, 3, 4, 5
DECISION_NAMES = {DEC_HEADER: "header", DEC_LAYLINE: "layline", DEC_LEG: "leg", DEC_CLEAR_AIR: "clear_air",
                  DEC_CROSSING: "crossing"}

# the events that keep their place in a full log (the kernel reserves slots for them)
KEY_EVENTS = (EV_START, EV_ROUNDING, EV_FINISH, EV_CAPSIZE, EV_DIVERGED, EV_OUT_OF_TIME)
