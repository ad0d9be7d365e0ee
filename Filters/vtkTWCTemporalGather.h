// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTWCTemporalGather
 * @brief   collects every time step of an algorithm's inputs
 *
 * The wavelet transform, the quantizer, the error filter and the writer need
 * the whole sequence before they can compute anything. This helper holds the
 * part they share, the vtkTemporalStatistics pattern (DESIGN.md §3):
 * RequestUpdateExtent asks every input for step k, RequestData keeps a
 * shallow copy of it and sets CONTINUE_EXECUTING until the last step is in.
 *
 * The steps stay cached until something upstream changes (the inputs'
 * pipeline MTime): moving through time downstream, or changing a property of
 * the owning algorithm only, does not read every step again. While the cache
 * is valid, an input above which this algorithm alone reads the pipeline is
 * asked for the step it already holds, so that nothing executes; where
 * outputs are shared (always, in ParaView) the inputs get the time asked
 * downstream, as from any filter.
 *
 * Input port 0 sets the time steps; the other ports are asked for the same
 * time values (a reader answers with its nearest step). An input without
 * TIME_STEPS is one step.
 *
 * Every input must be a vtkPointSet or a composite dataset of them
 * (vtkMultiBlockDataSet, vtkPartitionedDataSetCollection, ...: Exodus, IOSS,
 * glTF, Group Datasets). The owners' FillInputPortInformation
 * (DeclareInputTypes) takes any data object, so that vtkCompositeDataPipeline
 * hands them a composite dataset whole instead of running their temporal
 * loop once per block (which breaks the loop: issue 13), and so that another
 * type reaches the gather, which checks the input types at each pass and
 * fails, with a sentence naming the owner, the input and what it is, before
 * anything is read.
 *
 * Composite steps are joined into one point set as they come in
 * (twc::flattenDataObject: the leaves' points and cells in a row, with a
 * block table, GetBlocks), so that the owners compute on one point set as
 * for a plain input; OutputStep gives their results back in the input's
 * structure (the same type, hierarchy and block names).
 *
 * Streaming (SetStreaming): for an owner that consumes the steps in order
 * and needs none of them afterwards (the writer of a long sequence), the
 * same loop keeps only the step just produced: RequestData returns Step for
 * each, the owner takes it (GetCurrentFrame, GetCurrentStep) before the next
 * pass of the loop replaces it, and may go through all the steps again
 * (Rewind, after the last one) as many times as it needs. Nothing is cached.
 *
 * Not a vtkObject and not wrapped: a member of the algorithms that use it.
 */
#ifndef vtkTWCTemporalGather_h
#define vtkTWCTemporalGather_h

#include "TWCFiltersModule.h" // for export macro

#include "vtkSmartPointer.h" // for the frames
#include "vtkTimeStamp.h"    // for the gather time
#include "vtkType.h"         // for vtkMTimeType

#include "twcSequence.h" // for twc::Block

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

class vtkAlgorithm;
class vtkDataObject;
class vtkInformation;
class vtkInformationVector;
class vtkPointSet;
namespace twc
{
class BlockSplitter;
}

class TWCFILTERS_EXPORT vtkTWCTemporalGather
{
public:
  /// `label` names the owner in messages as the user sees it ("Temporal
  /// Wavelet Transform"); `portNames` its inputs, port 0 first ("input" when
  /// absent).
  vtkTWCTemporalGather(
    vtkAlgorithm* owner, const char* label, std::vector<std::string> portNames = {});

  enum Status
  {
    Failed,   ///< an input was missing or of a wrong type: the message is in GetError()
    Continue, ///< another step was asked for; nothing to output yet
    Ready,    ///< every step is in
    Step,     ///< streaming: one step is in (GetCurrentFrame); more may follow
  };

  ///@{
  /// Streaming: hand the steps over one at a time instead of keeping them
  /// (off by default). Set before the update that reads them, e.g. from the
  /// owner's RequestInformation; changing it drops what is kept.
  void SetStreaming(bool streaming);
  bool GetStreaming() const { return this->Streaming; }
  /// Streaming, after Step: the step's index, and its data on input `port`
  /// (a shallow copy, valid until the next step comes in).
  std::size_t GetCurrentStep() const { return this->Current; }
  vtkDataObject* GetCurrentFrame(int port) const;
  /// Streaming, after Step: whether it was the last step of the pass (the
  /// loop then ends unless Rewind is called).
  bool IsLastStep() const { return this->Current + 1 == this->TimeSteps.size(); }
  /// Streaming, after the last step: asks for every step again, from the
  /// first, in the same update (another pass over the input).
  void Rewind(vtkInformation* request);
  /// How many passes over the steps this update has begun (1 in the first).
  int GetPass() const { return this->Pass; }
  ///@}
  /// Stops the loop and drops what is kept: for an owner that fails while
  /// the steps come in.
  void Stop(vtkInformation* request);

  /// From RequestInformation: reads input 0's time steps and abandons a
  /// gathering left half-done (e.g. by an error) or whose inputs are not
  /// point sets.
  void RequestInformation(vtkInformationVector** inputVector);
  /// From RequestUpdateExtent: asks the inputs for the next step, or for
  /// what they hold when the cache is valid; nothing when an input is not a
  /// point set (RequestData then reports it).
  void RequestUpdateExtent(vtkInformationVector** inputVector);
  /// From RequestData: keeps the step just produced, or fails if an input
  /// is not a point set.
  Status RequestData(vtkInformation* request, vtkInformationVector** inputVector);
  /// True if every input's data object is a vtkPointSet or a composite
  /// dataset; else false, with GetError() saying what the input is.
  bool CheckInputTypes(vtkInformationVector** inputVector);
  /// What the owners' FillInputPortInformation declares (vtkDataObject,
  /// checked by CheckInputTypes: see the .cxx for why).
  static void DeclareInputTypes(vtkInformation* info);
  /// The block table of input `port`'s steps (empty for a plain point set).
  const std::vector<twc::Block>& GetBlocks(int port) const;
  /// The sentence FillInputPortInformation's callers and the gather use for
  /// an input of another type (`label` the owner, `data` the input).
  static std::string WrongInputType(const std::string& label, const std::string& input, vtkDataObject* data);

  /// The time values of input 0 (one 0 if it has none).
  const std::vector<double>& GetTimeSteps() const { return this->TimeSteps; }
  std::size_t GetNumberOfSteps() const { return this->TimeSteps.size(); }
  /// Step k of input `port`, once Ready: a point set (a composite step
  /// joined into one, see GetBlocks).
  vtkDataObject* GetFrame(int port, std::size_t k) const;
  /// Increases each time a complete new set of steps is in: results computed
  /// from an older set are stale.
  vtkMTimeType GetGatherTime() const { return this->GatherStamp.GetMTime(); }
  /// The fraction of the steps gathered, for progress reports.
  double GetProgress() const;
  /// Reports `fraction` (0 to 1) of the owner's work as its progress, never
  /// less than what it reported since the last EndProgress(): one execution
  /// of the owner (all the passes of its temporal loop, then its work) shows
  /// a progress bar that never steps back, even if a stage's own fractions
  /// (the encoder's) did. (The executive reports 0 once before and 1 once
  /// after the whole temporal loop, not around each pass.)
  void ReportProgress(double fraction);
  /// Ends what ReportProgress holds, once the owner's work is done (or
  /// failed), so that the next execution starts from 0.
  void EndProgress();
  /// Calls EndProgress() when it goes out of scope: declared once the steps
  /// are in, so that every return of the owner's last pass (errors too) ends it.
  class ProgressScope
  {
  public:
    explicit ProgressScope(vtkTWCTemporalGather& gather)
      : Gather(gather)
    {
    }
    ~ProgressScope() { this->Gather.EndProgress(); }
    ProgressScope(const ProgressScope&) = delete;
    ProgressScope& operator=(const ProgressScope&) = delete;

  private:
    vtkTWCTemporalGather& Gather;
  };
  /// The step nearest to time t.
  std::size_t NearestStep(double t) const;
  /// The step an output is asked for (UPDATE_TIME_STEP, or the first).
  std::size_t RequestedStep(vtkInformation* outInfo) const;
  /// The start of every gathering filter's RequestData: calls RequestData,
  /// reports a failure as the owner's error and the gathering as its
  /// progress (`share`: the part of the filter's work the reading is).
  /// Returns true once every step is in; else `result` is what the
  /// filter's RequestData returns.
  bool Gathered(vtkInformation* request, vtkInformationVector** inputVector, double share,
    int& result);
  /// Whether results computed at `resultTime` predate the owner's last
  /// change or the last complete set of steps.
  bool Stale(vtkMTimeType resultTime) const;
  /// Fills output 0 with results[k] (shallow) for the step k it asks for,
  /// stamped with that step's time: the last part of every gathering
  /// filter's RequestData. For a composite input 0 the result is split back
  /// into its blocks, in the input's structure. Returns 1, as RequestData
  /// does, or 0 with an error if the result cannot be split.
  int OutputStep(vtkInformationVector* outputVector,
    const std::vector<vtkSmartPointer<vtkPointSet>>& results);
  /// Drops the frames: the next update gathers again.
  void Release();
  const std::string& GetError() const { return this->Error; }

private:
  vtkMTimeType UpstreamMTime() const;
  /// Stops a gathering and drops its steps (after an error).
  void Abandon();

  vtkAlgorithm* Owner;
  std::string Label;
  std::vector<std::string> PortNames;
  std::vector<double> TimeSteps;
  std::vector<std::vector<vtkSmartPointer<vtkDataObject>>> Frames; // [port][step]
  std::vector<std::vector<twc::Block>> Blocks;                      // [port], of step 0
  std::vector<vtkSmartPointer<vtkDataObject>> Structures; // [port]: step 0 when composite
  std::shared_ptr<twc::BlockSplitter> Splitter;            // port 0's, for OutputStep
  std::size_t Index = 0;
  int Retries = 0; // of the current step, see RequestData
  bool Gathering = false;
  bool Complete = false;
  vtkMTimeType UpstreamTime = 0;
  vtkTimeStamp GatherStamp;
  bool HasTime = false;
  bool Streaming = false;
  std::size_t Current = 0; // streaming: the step kept
  int Pass = 0;            // streaming: passes begun in this update
  double ProgressReported = 0; // the most ReportProgress reported since EndProgress
  std::string Error;
};

#endif
