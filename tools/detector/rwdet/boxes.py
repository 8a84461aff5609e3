"""Box helpers on numpy arrays of corner boxes [x0, y0, x1, y1], shared by the data pipeline,
the score calibration and the training-time evaluation."""
import numpy as np

# A detection matches a truth box of its class at this IoU: the paper's confusion matrices are
# taken at 0.3 (roadwork eval-detector's default --iou); 0.5 is the stricter COCO-style figure.
MATCH_IOU = 0.3


def box_iou(a, b):
    """IoU matrix [len(a), len(b)]."""
    x1 = np.maximum(a[:, None, 0], b[None, :, 0]); y1 = np.maximum(a[:, None, 1], b[None, :, 1])
    x2 = np.minimum(a[:, None, 2], b[None, :, 2]); y2 = np.minimum(a[:, None, 3], b[None, :, 3])
    inter = np.clip(x2 - x1, 0, None) * np.clip(y2 - y1, 0, None)
    aa = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1]); ab = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    return inter / (aa[:, None] + ab[None, :] - inter + 1e-9)


def nms(boxes, scores, iou):
    """Greedy NMS: indices kept, highest score first."""
    order = np.argsort(-scores, kind="stable")
    keep = []
    while len(order):
        i = order[0]
        keep.append(int(i))
        if len(order) == 1:
            break
        order = order[1:][box_iou(boxes[i:i + 1], boxes[order[1:]])[0] <= iou]
    return keep
