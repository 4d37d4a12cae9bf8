// The kd-tree packer (Jim Scott, "Packing Lightmaps", 2001): a binary tree whose leaves are free
// rectangles. A chart's bounding rectangle (plus padding) goes into the first free leaf it fits; the leaf
// is split along the longer leftover side, and the rectangle placed in the first part. Each node keeps
// the largest free width and height below it, so whole subtrees are skipped.
#include <algorithm>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

class KdTreePacker final : public PagePacker {
 public:
  KdTreePacker(int width, int height) : width_(width), height_(height) {}

  bool try_place(const Footprint& fp, int padding, Placement& out) override {
    if (nodes_.empty()) start(padding);
    const int rw = fp.width + padding, rh = fp.height + padding;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      int i = stack.back();
      stack.pop_back();
      if (nodes_[i].max_w < rw || nodes_[i].max_h < rh) continue;
      if (nodes_[i].child[0] >= 0) {
        stack.push_back(nodes_[i].child[1]);
        stack.push_back(nodes_[i].child[0]);
        continue;
      }
      // A free leaf that fits: split until the rectangle fills a leaf exactly.
      while (nodes_[i].w != rw || nodes_[i].h != rh) {
        Node n = nodes_[i];
        int dw = n.w - rw, dh = n.h - rh;
        Node a = n, b = n;
        if (dw > dh) {
          a.w = rw;
          b.x = n.x + rw, b.w = dw;
        } else {
          a.h = rh;
          b.y = n.y + rh, b.h = dh;
        }
        a.parent = b.parent = i;
        a.child[0] = a.child[1] = b.child[0] = b.child[1] = -1;
        a.max_w = a.w, a.max_h = a.h, b.max_w = b.w, b.max_h = b.h;
        nodes_[i].child[0] = int(nodes_.size());
        nodes_[i].child[1] = int(nodes_.size() + 1);
        nodes_.push_back(a);
        nodes_.push_back(b);
        i = nodes_[i].child[0];
      }
      out.x = nodes_[i].x;
      out.y = nodes_[i].y;
      out.turned = false;
      nodes_[i].max_w = nodes_[i].max_h = 0;  // used
      for (int p = nodes_[i].parent; p >= 0; p = nodes_[p].parent) {
        const Node &c0 = nodes_[nodes_[p].child[0]], &c1 = nodes_[nodes_[p].child[1]];
        nodes_[p].max_w = std::max(c0.max_w, c1.max_w);
        nodes_[p].max_h = std::max(c0.max_h, c1.max_h);
      }
      return true;
    }
    return false;
  }

  void snapshot() override { saved_ = nodes_; }
  void restore() override { nodes_ = saved_; }

 private:
  struct Node {
    int x = 0, y = 0, w = 0, h = 0;
    int child[2] = {-1, -1};
    int parent = -1;
    int max_w = 0, max_h = 0;  // largest free leaf below (componentwise)
  };

  // The root, on the first placement (which brings the padding).
  void start(int padding) {
    nodes_.clear();
    // The padding to the right of and below a chart may hang over the page edge.
    Node root;
    root.w = width_ + padding;
    root.h = height_ + padding;
    root.max_w = root.w;
    root.max_h = root.h;
    nodes_.push_back(root);
  }

  int width_, height_;
  std::vector<Node> nodes_, saved_;
};

}  // namespace

std::unique_ptr<PagePacker> make_kdtree_packer(int width, int height) {
  return std::make_unique<KdTreePacker>(width, height);
}

std::unique_ptr<PagePacker> make_packer(Packer kind, int width, int height) {
  return kind == Packer::kdtree ? make_kdtree_packer(width, height) : make_horizon_packer(width, height);
}

}  // namespace kiln::atlas::detail
