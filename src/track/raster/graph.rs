//! Track stage: the skeleton as a graph of line pieces between ends and junctions
//! (thesis §2.6.2), and its clean-up: whiskers and arrow heads pruned, small holes
//! closed, the two halves of a thick crossing merged into one node, gaps bridged.

use super::mask::{Grid, Pieces, FG, MARK};

/// A point in image pixel coordinates (x right, y down).
pub(super) type Px = [f64; 2];

/// An end, a junction, or a point on a loop.
#[derive(Debug, Clone)]
pub(super) struct Node {
    /// Position, px.
    pub pos: Px,
    /// The skeleton branches here: edge ends are trimmed here (see [`Graph::mark_junctions`]).
    pub junction: bool,
    /// Union-find parent (merged crossings).
    parent: usize,
    /// At a crossing, how far from the node each branch is cut off (where the two
    /// lines have drawn apart), px; 0 for the default [`Sizes::trim_px`].
    pub trim_px: f64,
    /// The mask piece it lies on.
    pub piece: usize,
}

/// A chain of skeleton pixels from node `a` to node `b`.
#[derive(Debug, Clone)]
pub(super) struct Edge {
    /// Start node.
    pub a: usize,
    /// End node.
    pub b: usize,
    /// Pixel centres from `a` to `b`.
    pub pts: Vec<Px>,
    /// Length along the pixels, px.
    pub len_px: f64,
    /// Still part of the graph.
    pub alive: bool,
}

/// Length of a polyline, px.
pub(super) fn polyline_px(pts: &[Px]) -> f64 {
    pts.windows(2).map(|w| dist(w[0], w[1])).sum()
}

/// Distance between two points, px.
pub(super) fn dist(a: Px, b: Px) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Straight points from `a` to `b`, at most 1 px apart, both ends left out.
pub(super) fn between(a: Px, b: Px) -> impl Iterator<Item = Px> {
    let n = dist(a, b).ceil().max(1.0) as usize;
    (1..n).map(move |k| {
        let t = k as f64 / n as f64;
        [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
    })
}

/// The skeleton graph.
#[derive(Debug, Clone, Default)]
pub(super) struct Graph {
    /// Nodes (merged ones point to their representative).
    pub nodes: Vec<Node>,
    /// Edges.
    pub edges: Vec<Edge>,
}

/// Size thresholds, all from the line width.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sizes {
    /// An end branch shorter than this off a junction is a whisker, px.
    pub spur_px: f64,
    /// A loop (or a pair of parallel branches) shorter than this is a hole, px.
    pub hole_px: f64,
    /// Two junctions closer than this are one crossing, px.
    pub merge_px: f64,
    /// Two junctions closer than this whose branches leave in an X are one crossing, px.
    pub cross_px: f64,
    /// Pixels cut off an edge at a junction (the skeleton bends into it), px.
    pub trim_px: f64,
    /// Length over which a branch's direction is taken, px.
    pub tangent_px: f64,
    /// Largest gap bridged between facing ends, px.
    pub gap_px: f64,
}

impl Sizes {
    /// Thresholds for a line `width_px` thick.
    pub fn for_width(width_px: f64) -> Sizes {
        let w = width_px.clamp(1.0, 1e4);
        Sizes {
            spur_px: 2.5 * w + 5.0,
            hole_px: 4.0 * w + 12.0,
            merge_px: 1.5 * w + 4.0,
            cross_px: 10.0 * w + 20.0,
            trim_px: w + 2.0,
            tangent_px: 2.0 * w + 8.0,
            gap_px: 3.0 * w + 24.0,
        }
    }
}

impl Graph {
    /// Build the graph of the thinned grid (skeleton pixels `skel`, ascending).
    pub fn build(grid: &mut Grid, skel: &[u32], pieces: &Pieces) -> Graph {
        let ring = grid.ring();
        let degree = |g: &Grid, i: usize| g.code(i, &ring).count_ones();
        // Node pixels: ends, branch points and isolated pixels; clustered 8-connectedly.
        let node_px: Vec<u32> = skel
            .iter()
            .copied()
            .filter(|&i| degree(grid, i as usize) != 2)
            .collect();
        let mut node_of: std::collections::HashMap<u32, usize> =
            std::collections::HashMap::with_capacity(node_px.len());
        let mut g = Graph::default();
        let mut members: Vec<Vec<u32>> = Vec::new();
        for &seed in &node_px {
            if node_of.contains_key(&seed) {
                continue;
            }
            let id = g.nodes.len();
            let mut stack = vec![seed];
            node_of.insert(seed, id);
            let mut cluster = Vec::new();
            while let Some(i) = stack.pop() {
                cluster.push(i);
                for &o in &ring {
                    let j = (i as usize).wrapping_add_signed(o) as u32;
                    if grid.px[j as usize] & FG != 0
                        && degree(grid, j as usize) != 2
                        && !node_of.contains_key(&j)
                    {
                        node_of.insert(j, id);
                        stack.push(j);
                    }
                }
            }
            let n = cluster.len() as f64;
            let (sx, sy) = cluster.iter().fold((0.0, 0.0), |(sx, sy), &i| {
                let c = grid.centre(i as usize);
                (sx + c[0], sy + c[1])
            });
            g.nodes.push(Node {
                pos: [sx / n, sy / n],
                junction: cluster.iter().any(|&i| degree(grid, i as usize) >= 3),
                parent: id,
                trim_px: 0.0,
                piece: pieces.of(seed as usize),
            });
            members.push(cluster);
        }
        // Chains from every node pixel.
        for (id, cluster) in members.iter().enumerate() {
            for &n in cluster {
                for &o in &ring {
                    let q = (n as usize).wrapping_add_signed(o);
                    if grid.px[q] & (FG | MARK) != FG || node_of.contains_key(&(q as u32)) {
                        continue;
                    }
                    let (pts, end) = trace(grid, &ring, n as usize, q, &node_of);
                    let b = end.unwrap_or_else(|| {
                        // Defensive: a chain that ran into itself ends at a new node.
                        let last = pts.len() - 1;
                        g.nodes.push(Node {
                            pos: pts[last],
                            junction: false,
                            parent: g.nodes.len(),
                            trim_px: 0.0,
                            piece: g.nodes[id].piece,
                        });
                        g.nodes.len() - 1
                    });
                    g.push_edge(id, b, pts);
                }
            }
        }
        // Loops without any node: one node on each, one edge around.
        for &s in skel {
            let s = s as usize;
            if grid.px[s] & MARK != 0 || node_of.contains_key(&(s as u32)) {
                continue;
            }
            grid.px[s] |= MARK;
            let id = g.nodes.len();
            g.nodes.push(Node {
                pos: grid.centre(s),
                junction: false,
                parent: id,
                trim_px: 0.0,
                piece: pieces.of(s),
            });
            let mut one = std::collections::HashMap::new();
            one.insert(s as u32, id);
            let first = ring
                .iter()
                .map(|&o| s.wrapping_add_signed(o))
                .find(|&j| grid.px[j] & (FG | MARK) == FG);
            if let Some(q) = first {
                let (pts, _) = trace(grid, &ring, s, q, &one);
                g.push_edge(id, id, pts);
            }
        }
        for &i in skel {
            grid.px[i as usize] &= !MARK;
        }
        g
    }

    fn push_edge(&mut self, a: usize, b: usize, pts: Vec<Px>) {
        let len_px = polyline_px(&pts);
        self.edges.push(Edge {
            a,
            b,
            pts,
            len_px,
            alive: true,
        });
    }

    /// Representative of merged node `i`.
    pub fn find(&self, mut i: usize) -> usize {
        while self.nodes[i].parent != i {
            i = self.nodes[i].parent;
        }
        i
    }

    /// Edge ends at each (representative) node; a loop counts twice.
    pub fn degrees(&self) -> Vec<usize> {
        let mut d = vec![0; self.nodes.len()];
        for e in self.edges.iter().filter(|e| e.alive) {
            d[self.find(e.a)] += 1;
            d[self.find(e.b)] += 1;
        }
        d
    }

    /// Prune whiskers, close holes and merge split crossings until nothing changes.
    pub fn simplify(&mut self, s: &Sizes) {
        for _round in 0..64 {
            let mut changed = false;
            let mut deg = self.degrees();
            // Whiskers, shortest first: an end branch off a junction.
            let mut order: Vec<usize> = (0..self.edges.len())
                .filter(|&e| self.edges[e].alive && self.edges[e].len_px < s.spur_px)
                .collect();
            order.sort_by(|&x, &y| self.edges[x].len_px.total_cmp(&self.edges[y].len_px));
            for e in order {
                let (a, b) = (self.find(self.edges[e].a), self.find(self.edges[e].b));
                let spur = a != b && ((deg[a] == 1 && deg[b] >= 3) || (deg[b] == 1 && deg[a] >= 3));
                let hole = a == b && deg[a] > 2 && self.edges[e].len_px < s.hole_px;
                if spur || hole {
                    self.edges[e].alive = false;
                    deg[a] -= 1;
                    deg[b] -= 1;
                    changed = true;
                }
            }
            // Small loops on a junction, and pairs of short parallel branches (holes).
            let mut short: Vec<usize> = (0..self.edges.len())
                .filter(|&e| self.edges[e].alive && self.edges[e].len_px < s.hole_px)
                .collect();
            short.sort_by(|&x, &y| self.edges[x].len_px.total_cmp(&self.edges[y].len_px));
            let mut seen: std::collections::HashMap<(usize, usize), usize> =
                std::collections::HashMap::new();
            for e in short {
                let (a, b) = (self.find(self.edges[e].a), self.find(self.edges[e].b));
                if a == b {
                    if deg[a] > 2 {
                        self.edges[e].alive = false;
                        deg[a] -= 2;
                        changed = true;
                    }
                    continue;
                }
                let key = (a.min(b), a.max(b));
                if let std::collections::hash_map::Entry::Vacant(v) = seen.entry(key) {
                    v.insert(e);
                } else {
                    self.edges[e].alive = false;
                    deg[a] -= 1;
                    deg[b] -= 1;
                    changed = true;
                }
            }
            // Split crossings: two junctions joined by a short branch are one; so are two
            // junctions of three branches joined by a longer one where the other branches
            // leave in an X (two lines crossing at a shallow angle share a stretch of
            // skeleton: both lines run through it).
            for e in 0..self.edges.len() {
                if !self.edges[e].alive || self.edges[e].len_px >= s.cross_px {
                    continue;
                }
                let (a, b) = (self.find(self.edges[e].a), self.find(self.edges[e].b));
                let x_shaped = || deg[a] == 3 && deg[b] == 3 && self.is_x(e, a, b, s);
                if a != b
                    && deg[a] >= 3
                    && deg[b] >= 3
                    && (self.edges[e].len_px < s.merge_px || x_shaped())
                {
                    self.edges[e].alive = false;
                    let (wa, wb) = (deg[a] as f64, deg[b] as f64);
                    let (pa, pb) = (self.nodes[a].pos, self.nodes[b].pos);
                    self.nodes[b].pos = [
                        (pa[0] * wa + pb[0] * wb) / (wa + wb),
                        (pa[1] * wa + pb[1] * wb) / (wa + wb),
                    ];
                    self.nodes[b].junction = true;
                    self.nodes[a].parent = b;
                    deg[b] = deg[a] + deg[b] - 2;
                    deg[a] = 0;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Unit direction in which alive edge `e` leaves node `n` (representative), taken
    /// between `from_px` and `from_px + len_px` along it (capped to the edge).
    pub fn leaving(&self, e: usize, n: usize, from_px: f64, len_px: f64) -> Px {
        let edge = &self.edges[e];
        let mut p: Vec<Px> = edge.pts.clone();
        if self.find(edge.a) != n {
            p.reverse();
        }
        let at = |px: f64| {
            let mut d = 0.0;
            for k in 1..p.len() {
                d += dist(p[k - 1], p[k]);
                if d >= px {
                    return p[k];
                }
            }
            p[p.len() - 1]
        };
        let from = from_px.min(edge.len_px / 3.0);
        let (u, v) = (at(from), at(from + len_px));
        let d = dist(u, v);
        if d == 0.0 {
            return [0.0, 0.0];
        }
        [(v[0] - u[0]) / d, (v[1] - u[1]) / d]
    }

    /// Edge `m` joins junctions `a` and `b` (three branches each) in an X: the other two
    /// branches at `a` leave away from `b` and those at `b` away from `a`, each pair on
    /// either side of the line through `m`.
    fn is_x(&self, m: usize, a: usize, b: usize, s: &Sizes) -> bool {
        let u = {
            let (pa, pb) = (self.nodes[a].pos, self.nodes[b].pos);
            let d = dist(pa, pb);
            if d == 0.0 {
                return false;
            }
            [(pb[0] - pa[0]) / d, (pb[1] - pa[1]) / d]
        };
        let others = |n: usize| -> Vec<Px> {
            self.edges
                .iter()
                .enumerate()
                .filter(|(k, e)| *k != m && e.alive && (self.find(e.a) == n || self.find(e.b) == n))
                .map(|(k, _)| self.leaving(k, n, s.trim_px, s.tangent_px))
                .collect()
        };
        let side = |t: Px| u[0] * t[1] - u[1] * t[0];
        let check = |n: usize, sign: f64| {
            let t = others(n);
            t.len() == 2
                && t.iter().all(|d| sign * (d[0] * u[0] + d[1] * u[1]) > 0.5)
                && side(t[0]) * side(t[1]) < 0.0
        };
        check(a, -1.0) && check(b, 1.0)
    }

    /// Junctions are the nodes where three or more branches remain after clean-up (a
    /// pruned whisker's base is not one: its kink is left to the centring). At a
    /// crossing (four branches in two straight pairs) the branches are cut off where the
    /// two lines have drawn a line width apart, so that neither the walk's directions nor
    /// the centring see the other line.
    pub fn mark_junctions(&mut self, s: &Sizes, width_px: f64) {
        let deg = self.degrees();
        for (n, d) in deg.iter().enumerate() {
            self.nodes[n].junction = *d >= 3;
        }
        let fours: Vec<usize> = (0..self.nodes.len())
            .filter(|&n| deg[n] == 4 && self.find(n) == n)
            .collect();
        for n in fours {
            let inc: Vec<usize> = (0..self.edges.len())
                .filter(|&k| {
                    let e = &self.edges[k];
                    e.alive && e.a != e.b && (self.find(e.a) == n || self.find(e.b) == n)
                })
                .collect();
            if inc.len() != 4 {
                continue;
            }
            let mut trim = s.trim_px.max(self.nodes[n].trim_px);
            for _ in 0..2 {
                let d: Vec<Px> = inc
                    .iter()
                    .map(|&k| self.leaving(k, n, trim, s.tangent_px))
                    .collect();
                // The most opposite pair is one line, the other two the other line.
                let dot = |i: usize, j: usize| d[i][0] * d[j][0] + d[i][1] * d[j][1];
                let (i, j) = [(0, 1), (0, 2), (0, 3)]
                    .into_iter()
                    .min_by(|x, y| dot(x.0, x.1).total_cmp(&dot(y.0, y.1)))
                    .unwrap_or((0, 1));
                let (k, l) = match (i, j) {
                    (0, 1) => (2, 3),
                    (0, 2) => (1, 3),
                    _ => (1, 2),
                };
                if dot(i, j) > -0.7 || dot(k, l) > -0.7 {
                    break;
                }
                let line = |a: usize, b: usize| [d[a][0] - d[b][0], d[a][1] - d[b][1]];
                let (p, q) = (line(i, j), line(k, l));
                let cos = ((p[0] * q[0] + p[1] * q[1]) / (p[0].hypot(p[1]) * q[0].hypot(q[1])))
                    .abs()
                    .clamp(0.0, 1.0);
                // Half the crossing angle; the lines are 2 d sin(θ/2) apart at d.
                let half_sin = ((1.0 - cos) / 2.0).sqrt().max(0.05);
                trim = ((width_px + 5.0) / (2.0 * half_sin) + 2.0)
                    .clamp(s.trim_px, 12.0 * width_px + 20.0);
            }
            self.nodes[n].trim_px = trim;
        }
    }

    /// Direction pointing out of the line at end node `n` (degree 1), and its edge.
    pub fn end_tangent(&self, n: usize, s: &Sizes) -> Option<(usize, Px)> {
        let (e, edge) = self
            .edges
            .iter()
            .enumerate()
            .find(|(_, e)| e.alive && (self.find(e.a) == n || self.find(e.b) == n))?;
        let k = (s.tangent_px.ceil() as usize).min(edge.pts.len() - 1);
        let (tip, inner) = if self.find(edge.a) == n {
            (edge.pts[0], edge.pts[k])
        } else {
            let l = edge.pts.len() - 1;
            (edge.pts[l], edge.pts[l - k])
        };
        let d = dist(tip, inner);
        (d > 0.0).then(|| (e, [(tip[0] - inner[0]) / d, (tip[1] - inner[1]) / d]))
    }

    /// Join ends that face each other across a small gap; `line_like` says which mask
    /// pieces are lines (not icons). Returns each bridge's length and midpoint.
    pub fn bridge(&mut self, s: &Sizes, line_like: &[bool]) -> Vec<(f64, Px)> {
        let deg = self.degrees();
        let ends: Vec<(usize, usize, Px)> = (0..self.nodes.len())
            .filter(|&n| {
                deg[n] == 1 && line_like.get(self.nodes[n].piece).copied().unwrap_or(false)
            })
            .filter_map(|n| self.end_tangent(n, s).map(|(e, t)| (n, e, t)))
            .collect();
        let mut pairs = Vec::new();
        for i in 0..ends.len() {
            for j in i + 1..ends.len() {
                let (ni, ei, ti) = ends[i];
                let (nj, ej, tj) = ends[j];
                let (pi, pj) = (self.nodes[ni].pos, self.nodes[nj].pos);
                let gap = dist(pi, pj);
                if gap > s.gap_px || gap == 0.0 {
                    continue;
                }
                if ei == ej && self.edges[ei].len_px < 4.0 * gap + s.spur_px {
                    continue;
                }
                let u = [(pj[0] - pi[0]) / gap, (pj[1] - pi[1]) / gap];
                let facing =
                    ti[0] * u[0] + ti[1] * u[1] >= 0.6 && -(tj[0] * u[0] + tj[1] * u[1]) >= 0.6;
                if facing {
                    pairs.push((gap, ni, nj));
                }
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut used = vec![false; self.nodes.len()];
        let mut made = Vec::new();
        for (gap, ni, nj) in pairs {
            if used[ni] || used[nj] {
                continue;
            }
            used[ni] = true;
            used[nj] = true;
            let (pi, pj) = (self.nodes[ni].pos, self.nodes[nj].pos);
            let mut pts = vec![pi];
            pts.extend(between(pi, pj));
            pts.push(pj);
            self.push_edge(ni, nj, pts);
            made.push((gap, [(pi[0] + pj[0]) / 2.0, (pi[1] + pj[1]) / 2.0]));
        }
        made
    }

    /// Connected groups of alive edges: the group of each node (`usize::MAX` for nodes
    /// without edges) and the number of groups.
    pub fn groups(&self) -> (Vec<usize>, usize) {
        let n = self.nodes.len();
        let mut p: Vec<usize> = (0..n).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        let mut has = vec![false; n];
        for e in self.edges.iter().filter(|e| e.alive) {
            let (a, b) = (self.find(e.a), self.find(e.b));
            has[a] = true;
            has[b] = true;
            let (ra, rb) = (root(&mut p, a), root(&mut p, b));
            p[ra] = rb;
        }
        let mut id = vec![usize::MAX; n];
        let mut count = 0;
        let mut label = std::collections::HashMap::new();
        for i in 0..n {
            if has[i] {
                let r = root(&mut p, i);
                id[i] = *label.entry(r).or_insert_with(|| {
                    count += 1;
                    count - 1
                });
            }
        }
        (id, count)
    }
}

/// Follow a chain of two-neighbour pixels from node pixel `n` through `q` until a node
/// pixel; marks the chain's pixels. Returns the centres and the node reached.
fn trace(
    grid: &mut Grid,
    ring: &[isize; 8],
    n: usize,
    q: usize,
    node_of: &std::collections::HashMap<u32, usize>,
) -> (Vec<Px>, Option<usize>) {
    let mut pts = vec![grid.centre(n), grid.centre(q)];
    grid.px[q] |= MARK;
    let (mut prev, mut cur) = (n, q);
    loop {
        let mut next = None;
        for &o in ring {
            let j = cur.wrapping_add_signed(o);
            if j != prev && grid.px[j] & FG != 0 {
                if let Some(&id) = node_of.get(&(j as u32)) {
                    // Reaching a node pixel ends the chain (prefer it over a chain pixel).
                    pts.push(grid.centre(j));
                    return (pts, Some(id));
                }
                if grid.px[j] & MARK == 0 && next.is_none() {
                    next = Some(j);
                }
            }
        }
        match next {
            Some(j) => {
                grid.px[j] |= MARK;
                pts.push(grid.centre(j));
                prev = cur;
                cur = j;
            }
            None => return (pts, None),
        }
    }
}
