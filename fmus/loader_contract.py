"""The number of the contract between our FMUs' Python side and the loader in front of them.

The contract is what each side reads of the other: the record the build writes for the loader
(resources/aresi_loader.cfg), the stub's `_aresi_take`, and the methods of the model's object the
loader calls (AresiSlave: real_reader, integer_reader, real_writer, do_step, _get_log_queue,
instance_name, _aresi_exit_init, _aresi_state_refusal), with their arguments and results. A change
to any of them is a new number here and in fmus/loader/loader.h (LOADER_CONTRACT) together: the
build refuses to compile a loader whose number differs, the loader refuses a record of another
number, and keeps a model object of another number off its fast path.
"""

LOADER_CONTRACT = 1
