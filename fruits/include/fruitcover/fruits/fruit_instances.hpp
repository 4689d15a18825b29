#pragma once
/// @file
/// Which fruit each ROI voxel belongs to. Every scan's fruit segments (one per fruit visible in
/// the frame, perception/fruit_segmentation.hpp) are associated with the instances the map holds
/// by the votes of their voxels; the voxels then vote for the instance they were given. Evidence
/// for merging and splitting accumulates over frames:
/// - two segments of one frame that pick the same instance split it (the weaker one starts a new
///   instance), and any two instances seen as separate segments of one frame gain a "separate" vote;
/// - one segment that covers two instances gives them a "same" vote;
/// - instances are reported merged when their "same" votes outnumber their "separate" votes, or
///   when their voxels touch and they were never seen apart more often than together (one fruit
///   first seen from two sides that no frame has shown whole yet).
/// A touching pair is one blob in the voxel grid but two segments in most frames, so it stays two
/// fruits; one fruit cut in two by a stem in a few frames is whole in the others and merges back.

#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/parameters.hpp"
#include "fruitcover/core/scan.hpp"
#include "fruitcover/map/roi_octree.hpp"
#include "fruitcover/fruits/shape_fit.hpp"

#include <octomap/OcTreeKey.h>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace fruitcover::fruits {

/// Association and reporting rules of fruit instances (in the `map` section as instance_*).
struct InstanceParams {
  double assign_share = 0.5;      ///< a segment joins the instance holding this share of its labelled voxels
  double labelled_share = 0.3;    ///< … when at least this share of its voxels is labelled at all (else it starts one)
  double overlap_share = 0.2;     ///< a second instance holding this share of a segment's labelled voxels gets a "same" vote
  int min_segment_voxels = 3;     ///< smaller segments only add points to the voxels' current instances
  double split_aspect = 1.7;      ///< a part whose fitted shape is this much longer than wide is split in two
  double explained_share = 0.6;   ///< a part with this share of its points on a larger neighbour's shape joins it
  /// A part that no single neighbour explains but two larger neighbours' shapes do, for this share
  /// of its points, is shared out between them (a segment across two touching fruits).
  double straddle_share = 0.75;
  /// Parts of a fruit seen around a leaf lie apart with a gap between them; two parts within this
  /// gap (m) that no frame showed as separate segments join when one compact shape fits both.
  double fragment_gap = 0.045;
  double max_semi_axis = 0.05;    ///< … a shape with a longer semi-axis (m) spans two fruits (and is split when it does)
  /// An oversized part's two halves are two fruits when their centres lie this share of the sum of
  /// their mean semi-axes apart (halves of one fruit's surface fit shapes about one centre).
  double apart_share = 0.75;
  double fragment_share = 0.85;   ///< … and that has this share of each part's points within a voxel of its surface
  /// Instances whose fitted shape has less of its surface near their voxels are not reported:
  /// their points do not support a closed shape (a fruit seen from one side has about half).
  double min_surface_seen = 0.15;
  int min_voxels = 10;            ///< instances with fewer ROI voxels are not reported (as clusters, REFERENCE §7)
};

/// One fruit as the map holds it.
struct FruitInstance {
  int id = 0;                      ///< stable over a trial (the lowest id of a merged set)
  std::vector<octomap::OcTreeKey> voxels;  ///< the map's ROI voxels that belong to it
  Superellipsoid shape;            ///< fitted to the mean observed point of each voxel
  double fit_rms = 0.0;            ///< RMS distance of those points to the shape (m)
  double volume = 0.0;             ///< of the shape (m³)
  double surface_seen = 0.0;       ///< share of the shape's surface within a voxel of an observed one
  /// Mean of the unit directions from the centre to the shape's surface points not near an
  /// observed voxel (not normalised: its length is the unseen share's lean; zero when all seen).
  Vec3 unseen_direction = Vec3::Zero();
  Aabb box;                        ///< union of its voxel cubes

  Vec3 center() const { return shape.center; }
};

/// The instance labels of the map's ROI voxels; RoiMap owns one and feeds it every scan.
class FruitInstanceTracker {
 public:
  explicit FruitInstanceTracker(InstanceParams params = {});

  /// Associates the fruit segments of `scan` (a scan without segments only adds points).
  void insert(const map::RoiOcTree& tree, const LabelledScan& scan);
  /// The instances over the map's current ROI voxels: unlabelled ROI voxels join the instance of
  /// a 26-neighbour; each instance's 26-connected parts are reported apart; sorted by id.
  std::vector<FruitInstance> instances(const map::RoiOcTree& tree, const octomap::KeySet& roi_voxels,
                                       const ShapeFitParams& fit = {}) const;
  /// The same put together over the whole map at once, without interaction groups or their
  /// memo: the reference instances() is tested against (slower: every fit and merge is redone).
  std::vector<FruitInstance> instancesWithoutGroups(const map::RoiOcTree& tree, const octomap::KeySet& roi_voxels,
                                                    const ShapeFitParams& fit = {}) const;
  void clear();
  /// Instance ids created so far (merged or not).
  int createdInstances() const { return next_id_ - 1; }
  /// Each instance id's root after merges (index id; the lowest id of its merged set): pairs more
  /// frames saw as one segment than as two, then instances whose voxels touch and that were not
  /// seen apart more often than together.
  std::vector<int> mergedRoots() const;
  /// Whether the voxels' labels and the touching pairs between instances, which insert keeps up
  /// to date from the voxels a scan changed, are those recounted from every voxel (what
  /// mergedRoots used to do after every scan; the check the bookkeeping is tested with).
  bool bookkeepingMatchesARecount() const;
  const InstanceParams& params() const { return params_; }

 private:
  struct VoxelRecord {
    Eigen::Vector3d point_sum = Eigen::Vector3d::Zero();
    std::uint32_t points = 0;
    std::vector<std::pair<int, std::uint32_t>> votes;  ///< (instance, votes), few entries
    int label = 0;  ///< labelOf(votes) under first_roots_, kept up to date by insert
  };
  /// Touching voxel pairs (each counted from both sides) by the pair of their labels, smaller first.
  using TouchCounts = std::map<std::pair<int, int>, std::int64_t>;
  struct InstanceEvidence {
    Eigen::Vector3d view_sum = Eigen::Vector3d::Zero();  ///< sum of unit view directions onto it
  };
  /// One connected part of an instance's voxels while instances are put together.
  struct Candidate {
    int id = 0;
    int label = 0;  ///< the (merged) instance its voxels vote for; 0 for voxels no segment reached
    std::vector<octomap::OcTreeKey> members;  ///< paired with `points` by index
    std::vector<Vec3> points;
    Vec3 view_sum = Vec3::Zero();
    ShapeFitResult fit;
    int merged_into = -1;
    int split_from = -1;  ///< for the second half of a split: the index of the candidate split
  };
  /// What one interaction group of candidates (resolveGroup) gives: its reported instances, each
  /// id a group-local one (below `candidates` the index of the candidate it grew from, else
  /// `candidates` + k for the k-th split), and the candidate each split came from.
  struct GroupResult {
    std::vector<FruitInstance> instances;
    std::vector<std::size_t> split_from;
  };
  /// Frames that showed two roots as separate segments (separateVotesByRoots).
  using SeparateVotes = std::map<std::pair<int, int>, int>;
  using KeyIndex = std::unordered_map<octomap::OcTreeKey, int, octomap::OcTreeKey::KeyHash>;
  int labelOf(const VoxelRecord& record, const std::vector<int>& root) const;
  /// The 26-connected parts of equal label of the ROI voxels `keys` (sorted), each sorted, with
  /// its label: a voxel's instance under `root`, or that of the nearest labelled voxel it is
  /// connected to, or 0.
  struct LabelledParts {
    std::vector<std::vector<octomap::OcTreeKey>> parts;
    std::vector<int> labels;
  };
  LabelledParts labelledParts(const std::vector<octomap::OcTreeKey>& keys, const std::vector<int>& root) const;
  /// instances() with `grouped` or as one group.
  std::vector<FruitInstance> putTogether(const map::RoiOcTree& tree, const octomap::KeySet& roi_voxels,
                                         const ShapeFitParams& fit, bool grouped) const;
  /// The roots after the first rule alone (pairs seen as one segment more often than as two), flattened.
  std::vector<int> firstRoots() const;
  /// The second rule on top of `first` with the given touching pairs.
  std::vector<int> rootsWithTouching(std::vector<int> first, const TouchCounts& touching) const;
  /// Every touching pair of differently labelled voxels, with labels from `label(record)`.
  template <class LabelOf>
  TouchCounts countTouching(LabelOf&& label) const;
  /// Brings the voxels' labels and touch_counts_ up to the current votes: the voxels in
  /// changed_voxels_ only while the first rule's roots of older ids stay, else every voxel.
  void refreshLabels();
  Vec3 observedPoint(const map::RoiOcTree& tree, const octomap::OcTreeKey& key) const;
  ShapeFitResult fitCandidate(const Candidate& c, const ShapeFitParams& fit) const;
  void mergeExplainedParts(std::vector<Candidate>& candidates, double resolution, const ShapeFitParams& fit) const;
  void mergeFragments(std::vector<Candidate>& candidates, const SeparateVotes& separate, double resolution,
                      const ShapeFitParams& fit) const;
  /// Candidates that may act on each other while instances are put together (parts within two
  /// voxels, fragments within fragment_gap, closed under the hull of what may merge), as index
  /// lists in ascending order; groups ordered by their first index.
  std::vector<std::vector<std::size_t>> interactionGroups(const std::vector<Candidate>& candidates, double resolution) const;
  /// Fits, merges, splits and refines one interaction group (candidates in their global order,
  /// ids group-local) and makes its instances: what instances() did over the whole map, which
  /// gives the same, since nothing acts across groups.
  GroupResult resolveGroup(std::vector<Candidate> candidates, const SeparateVotes& separate, const map::RoiOcTree& tree,
                           const ShapeFitParams& fit) const;
  /// Shares out part `b` between the two larger neighbours whose shapes explain it together;
  /// false when no pair does.
  bool dissolveBetweenNeighbours(std::vector<Candidate>& candidates, std::vector<std::set<std::size_t>>& adjacent,
                                 std::size_t b, double resolution, const ShapeFitParams& fit) const;
  /// Frames that showed two instances (roots under `root`) as separate segments, by the pair of
  /// roots (smaller first), over every pair of segment ids: one pass over the votes, so that a
  /// call's cost does not grow with the pairs it asks about (a row's thousands of fruits).
  SeparateVotes separateVotesByRoots(const std::vector<int>& root) const;
  /// Splits parts whose shape is too long or too large for one fruit in two (see the definition).
  void splitElongated(std::vector<Candidate>& candidates, int& next_extra_id, double resolution,
                      const ShapeFitParams& fit) const;
  /// Moves points between the two halves of a split to the half whose surface is nearer.
  /// Whether the halves of a split oversized part are two fruit-sized shapes side by side.
  bool twoFruitsSideBySide(const Superellipsoid& a, const Superellipsoid& b) const;
  static void refineSplit(Candidate& a, Candidate& b, double resolution, const ShapeFitParams& fit);
  void refineTouching(std::vector<Candidate>& candidates, double resolution, const ShapeFitParams& fit) const;
  /// Share of `points` inside `shape` (when `inside_counts`) or within `tolerance` of its surface
  /// (radial distance).
  static double explainedShare(const Superellipsoid& shape, const std::vector<Vec3>& points, double tolerance,
                               bool inside_counts = true);
  static double surfaceShare(const Superellipsoid& shape, const std::vector<Vec3>& points, double tolerance) {
    return explainedShare(shape, points, tolerance, false);
  }
  static FruitInstance makeInstance(const map::RoiOcTree& tree, const Candidate& c);

  InstanceParams params_;
  std::unordered_map<octomap::OcTreeKey, VoxelRecord, octomap::OcTreeKey::KeyHash> voxels_;
  std::map<std::pair<int, int>, std::pair<int, int>> pair_votes_;  ///< (a < b) → (same, separate)
  std::vector<InstanceEvidence> evidence_;  ///< index id − 1
  int next_id_ = 1;
  /// The first rule's roots the voxels' labels are kept under, the touching pairs between those
  /// labels, and the voxels whose votes changed since (mergedRoots ran over every voxel and its 26
  /// neighbours three times a scan; a scan changes the votes of a few thousand of a row's million).
  std::vector<int> first_roots_;
  TouchCounts touch_counts_;
  std::vector<octomap::OcTreeKey> changed_voxels_;
  /// Shape fits by their exact input (points, view, parameters): instances() runs after every
  /// motion and most instances' voxels did not change since, so their fits are looked up, not
  /// redone (the same result bit for bit). Keeps two generations of about a million points each.
  struct FitMemo;
  std::shared_ptr<FitMemo> memo_;
  /// Interaction groups by their exact input (candidates' labels, voxels, points and view
  /// directions; the separate votes among their labels; the fit parameters): after a motion most
  /// of a row's groups lie where the camera did not look, so their instances are looked up, not
  /// put together again (the same result bit for bit). Keeps what the last two calls used.
  struct GroupMemo;
  std::shared_ptr<GroupMemo> group_memo_;
};

}  // namespace fruitcover::fruits
