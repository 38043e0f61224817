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
EVENT_NAMES = ("start", "rounding", "tack", "gybe", "layline", "shift", "finish", "capsize", "diverged",
               "out_of_time", "decision", "recovered", "aborted")

# boat status (DESIGN rule 7: a boat that fails is frozen with its status, the others sail on)
ST_RACING, ST_FINISHED, ST_CAPSIZED, ST_DIVERGED, ST_OUT_OF_TIME = range(5)
STATUS_NAMES = ("racing", "finished", "capsized", "diverged", "out_of_time")

# decision events a Python policy is asked about (DESIGN rule 9), and their names in the policy interface
DEC_NONE, DEC_HEADER, DEC_LAYLINE, DEC_LEG = 0, 1, 2, 3
DECISION_NAMES = {DEC_HEADER: "header", DEC_LAYLINE: "layline", DEC_LEG: "leg"}

# the events that keep their place in a full log (the kernel reserves slots for them)
KEY_EVENTS = (EV_START, EV_ROUNDING, EV_FINISH, EV_CAPSIZE, EV_DIVERGED, EV_OUT_OF_TIME)
