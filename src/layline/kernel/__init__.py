"""The compiled race kernel: one boat's step (``boat``), the fleet loops (``fleet``), the race state
(``state``) and the table of recorded variables (``record``). Layer 3 (DESIGN §1); the driver that
calls it is ``layline.race``."""
