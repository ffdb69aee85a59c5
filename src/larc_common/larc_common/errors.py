"""
The base class of every error a user causes and can fix.

Besides bad inputs (parameter files, routes, profiles, bags, outputs that exist), four trial
failures are user errors, because their cause is the configuration or a process the user
runs, which the message names, and a traceback would point at our code instead:
``PlantError`` (gains, route or disturbance drive the vehicle out of the model's domain),
``LockstepTimeoutError`` and ``GraphError`` (a node stopped or never connected; the message
names it and its log), ``OdometryTimeoutError`` (the vehicle driver sent no odometry).
"""


class UserError(Exception):
    """
    An error the user can fix: its message names the problem and the fix.

    Command lines and nodes print it in one line, without a traceback, and exit non-zero.
    Each subclass keeps its standard base too (``class ParameterError(UserError,
    ValueError)``), so ``except ValueError`` still catches it.
    """
