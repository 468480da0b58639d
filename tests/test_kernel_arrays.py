"""Arrays as the kernels take them (sumo_apf.kernel_arrays)."""
import numpy as np

from sumo_apf.kernel_arrays import is_kernel_array, kernel_array


def test_strided_read_only_and_scalar_inputs_become_writable_contiguous_floats():
    base = np.arange(12).reshape(3, 4)
    frozen = np.arange(4.0)
    frozen.flags.writeable = False
    for values, want in ((base[:, 1], [1.0, 5.0, 9.0]), (frozen, [0.0, 1.0, 2.0, 3.0]),
                         (2, [2.0]), (base[:2, :2], [0.0, 1.0, 4.0, 5.0])):
        a = kernel_array(values)
        assert a.dtype == np.float64 and a.ndim == 1 and a.flags.c_contiguous and a.flags.writeable
        np.testing.assert_array_equal(a, want)
    ready = np.arange(3.0)
    assert np.shares_memory(kernel_array(ready), ready)  # a ready array is not copied


def test_only_ready_arrays_count_as_kernel_arrays():
    frozen = np.arange(3.0)
    frozen.flags.writeable = False
    assert is_kernel_array(np.arange(3.0))
    for values in (np.arange(3), np.arange(6.0)[::2], np.zeros((2, 2)), frozen, 1.0, [1.0]):
        assert not is_kernel_array(values)
