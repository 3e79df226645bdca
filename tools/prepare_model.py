#!/usr/bin/python3
"""Rewrites an ONNX model into forms OpenCV 4.6's ONNX importer loads (evfuse's detector).

  /usr/bin/python3 tools/prepare_model.py IN.onnx OUT.onnx

Two rewrites, each printed on one line, then a summary:
- Identity nodes are removed and their consumers rewired to the Identity's input (OpenCV 4.6
  fails on an Identity of a constant: "Identity ... parse error: inputs.size()"). An Identity
  that produces a graph output keeps that name: its producer's output is renamed instead.
- Rank-5 constants (initializers or Constant nodes) with size-1 dimensions that feed Mul, Add,
  Sub or Div are tiled to the full shape they broadcast against (YOLOv7 --grid: the grid
  1x1xHxWx2 and the anchors 1x3x1x1x2; OpenCV 4.6 fails on them with "Assertion failed ...
  in function 'total'"). The other input's shape comes from onnx.shape_inference; a constant of
  one element becomes a scalar.
The opset and everything else are left untouched; onnx.checker validates the result.
Exit status: 0 done, 1 checker failure or bad arguments, 2 IN is not an ONNX model.
Needs Debian's python3-onnx (apt-get install python3-onnx).
"""

import sys

try:
    import numpy as np
    import onnx
    from onnx import numpy_helper, shape_inference
except ImportError:
    sys.exit("prepare_model.py: python3-onnx is missing: apt-get install -y python3-onnx "
             "(run with /usr/bin/python3)")

BROADCAST_OPS = ("Mul", "Add", "Sub", "Div")


def load(path):
    """The model, or exit 2 with a one-line message when `path` is not an ONNX model."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        print("prepare_model.py: %s: cannot read: %s" % (path, e.strerror), file=sys.stderr)
        sys.exit(2)
    try:
        model = onnx.load_from_string(data)
    except Exception as e:  # protobuf raises DecodeError, RuntimeWarning or ValueError
        print("prepare_model.py: %s: not an ONNX model (%s)" % (path, type(e).__name__),
              file=sys.stderr)
        sys.exit(2)
    if not model.graph.node or not model.opset_import:
        print("prepare_model.py: %s: not an ONNX model (no graph nodes or opset)" % path,
              file=sys.stderr)
        sys.exit(2)
    return model


def rename_uses(graph, old, new):
    """Every node input named `old` reads `new`."""
    for node in graph.node:
        for i, name in enumerate(node.input):
            if name == old:
                node.input[i] = new


def remove_identities(graph):
    """Removes Identity nodes; returns the number removed."""
    outputs = {o.name for o in graph.output}
    produced = {out for node in graph.node for out in node.output}
    removed = 0
    for node in list(graph.node):
        if node.op_type != "Identity":
            continue
        src, dst = node.input[0], node.output[0]
        if dst not in outputs:
            graph.node.remove(node)
            rename_uses(graph, dst, src)
        elif src in produced and src not in outputs:
            graph.node.remove(node)
            for other in graph.node:
                for i, name in enumerate(other.output):
                    if name == src:
                        other.output[i] = dst
            rename_uses(graph, src, dst)
            for info in graph.value_info:
                if info.name == src:
                    info.name = dst
        else:
            print("kept Identity %s -> %s (a graph output read from an input or constant)" %
                  (src, dst))
            continue
        removed += 1
        print("removed Identity %s -> %s" % (src, dst))
    return removed


def known_shapes(model):
    """Tensor name -> shape (a tuple of ints) where shape inference knows every dimension."""
    inferred = shape_inference.infer_shapes(model)
    shapes = {}
    infos = list(inferred.graph.value_info) + list(inferred.graph.input) + list(
        inferred.graph.output)
    for info in infos:
        dims = info.type.tensor_type.shape.dim
        if info.type.tensor_type.HasField("shape") and all(d.HasField("dim_value") for d in dims):
            shapes[info.name] = tuple(d.dim_value for d in dims)
    return shapes


def constants(graph):
    """Tensor name -> numpy array of initializers and Constant nodes (attribute `value`)."""
    values = {t.name: numpy_helper.to_array(t) for t in graph.initializer}
    for node in graph.node:
        if node.op_type == "Constant" and len(node.attribute) == 1 and \
                node.attribute[0].name == "value":
            values[node.output[0]] = numpy_helper.to_array(node.attribute[0].t)
    return values


def unique_name(graph, base):
    taken = {t.name for t in graph.initializer} | {o for n in graph.node for o in n.output} | {
        i.name for i in graph.input}
    name, k = base, 1
    while name in taken:
        name, k = "%s_%d" % (base, k), k + 1
    return name


def add_initializer(model, name, array):
    model.graph.initializer.append(numpy_helper.from_array(array, name))
    if model.ir_version < 4:  # initializers had to be graph inputs before IR 4
        model.graph.input.append(onnx.helper.make_tensor_value_info(
            name, onnx.helper.np_dtype_to_tensor_dtype(array.dtype)
            if hasattr(onnx.helper, "np_dtype_to_tensor_dtype") else
            onnx.mapping.NP_TYPE_TO_TENSOR_TYPE[array.dtype], list(array.shape)))


def expanded(value, other_shape):
    """The rank-5 constant `value` tiled to its broadcast shape with `other_shape`, or None."""
    if value.ndim != 5 or 1 not in value.shape:
        return None
    if value.size == 1:
        return value.reshape(())
    if other_shape is None:
        return None
    try:
        target = np.broadcast_shapes(value.shape, other_shape)
    except ValueError:
        return None
    if tuple(target) == value.shape:
        return None
    return np.ascontiguousarray(np.broadcast_to(value, target))


def expand_constants(model):
    """Tiles rank-5 broadcast constants of Mul/Add/Sub/Div; returns the number replaced."""
    graph = model.graph
    shapes = known_shapes(model)
    values = constants(graph)
    changed = 0
    for node in graph.node:
        if node.op_type not in BROADCAST_OPS or len(node.input) != 2:
            continue
        for k in (0, 1):
            name, other = node.input[k], node.input[1 - k]
            if name not in values:
                continue
            new = expanded(values[name], shapes.get(other))
            if new is None:
                continue
            new_name = unique_name(graph, name + "_expanded")
            add_initializer(model, new_name, new.astype(values[name].dtype))
            node.input[k] = new_name
            changed += 1
            print("expanded constant %s %s -> %s %s (input of %s %s)" %
                  (name, "x".join(map(str, values[name].shape)), new_name,
                   "x".join(map(str, new.shape)) or "scalar", node.op_type, node.name or "?"))
    drop_unused(graph)
    return changed


def drop_unused(graph):
    """Removes initializers and Constant nodes that nothing reads any more."""
    used = {i for n in graph.node for i in n.input} | {o.name for o in graph.output}
    for t in list(graph.initializer):
        if t.name not in used:
            graph.initializer.remove(t)
            for info in list(graph.input):
                if info.name == t.name:
                    graph.input.remove(info)
    for node in list(graph.node):
        if node.op_type == "Constant" and node.output[0] not in used:
            graph.node.remove(node)


def main():
    if len(sys.argv) != 3:
        print("usage: prepare_model.py IN.onnx OUT.onnx", file=sys.stderr)
        return 1
    src, dst = sys.argv[1], sys.argv[2]
    model = load(src)
    identities = remove_identities(model.graph)
    expansions = expand_constants(model)
    try:
        onnx.checker.check_model(model)
    except onnx.checker.ValidationError as e:
        print("prepare_model.py: the rewritten model fails onnx.checker: %s" %
              str(e).splitlines()[0], file=sys.stderr)
        return 1
    onnx.save(model, dst)
    print("prepare_model.py: %s -> %s: %d Identity nodes removed, %d constants expanded" %
          (src, dst, identities, expansions))
    return 0


if __name__ == "__main__":
    sys.exit(main())
