# Classes of eb.onnx (evfuse simulate's seven).
classes: [PEDESTRIAN, BICYCLE, CAR, MOTORCYCLE, BUS, TRUCK, TRAILER]
