<ServerManagerConfiguration>
  <!-- ================================================================== -->
  <ProxyGroup name="sources">
    <SourceProxy name="TWCReader" class="vtkTWCReader" label="TWC Reader">
      <Documentation short_help="Read a .twc compressed animated mesh."
                     long_help="Reads a .twc file (temporal wavelet compression of an animated mesh) as a temporal polydata or unstructured grid.">
        Reads a .twc file written by the TWC writer or the twc command-line tool:
        an animated mesh or time-varying point set compressed with a temporal
        wavelet transform (Payan and Antonini 2007). The file stays open and
        is decoded a time segment at a time: showing a time decodes the
        segment that holds it, and the last Segment Cache Size segments are
        kept, so that moving through time decodes each segment once (a file
        of one segment is decoded once, at the first update). All time steps
        share the same cells. Detail Levels decodes a reduced frame rate.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            animateable="0"
                            number_of_elements="1"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The .twc file to read.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues"
                            information_only="1"
                            repeatable="1">
        <TimeStepsInformationHelper />
        <Documentation>The time values of the decoded frames.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="DetailLevels"
                         label="Detail Levels"
                         command="SetDetailLevels"
                         number_of_elements="1"
                         default_values="-1">
        <!-- An enumeration rather than a range, so that the GUI says
             "Default" and not -1; in Python the value is the text:
             "Default" or "0".."24" (an integer works too). -->
        <EnumerationDomain name="enum">
          <Entry value="-1" text="Default" />
          <Entry value="0" text="0" />
          <Entry value="1" text="1" />
          <Entry value="2" text="2" />
          <Entry value="3" text="3" />
          <Entry value="4" text="4" />
          <Entry value="5" text="5" />
          <Entry value="6" text="6" />
          <Entry value="7" text="7" />
          <Entry value="8" text="8" />
          <Entry value="9" text="9" />
          <Entry value="10" text="10" />
          <Entry value="11" text="11" />
          <Entry value="12" text="12" />
          <Entry value="13" text="13" />
          <Entry value="14" text="14" />
          <Entry value="15" text="15" />
          <Entry value="16" text="16" />
          <Entry value="17" text="17" />
          <Entry value="18" text="18" />
          <Entry value="19" text="19" />
          <Entry value="20" text="20" />
          <Entry value="21" text="21" />
          <Entry value="22" text="22" />
          <Entry value="23" text="23" />
          <Entry value="24" text="24" />
        </EnumerationDomain>
        <Documentation>
          How many detail levels to decode, coarse first. Default: all of
          them, the full frame rate. With k of the file's N levels the
          sequence comes at 1/2^(N-k) of its frame rate (0: the approximation
          only), faster to decode and lighter in memory; more than N decodes
          everything.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SegmentCacheSize"
                         label="Segment Cache Size"
                         command="SetSegmentCacheSize"
                         number_of_elements="1"
                         default_values="2"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" />
        <Documentation>
          How many decoded time segments to keep (at least 1). With 2, the
          default, playing forward or backward, or a filter that asks for
          neighbouring times across a segment boundary, decodes each segment
          once. Each segment kept holds its frames decoded: about (segment
          length) x (points) x 12 bytes for float coordinates, 24 for double,
          plus the data arrays; a file of one segment is always kept whole.
        </Documentation>
      </IntVectorProperty>
      <!-- What the file holds, read with its header (UpdatePipelineInformation).
           Information-only properties are hidden (panel_visibility "never")
           unless told otherwise, and pvpython then defines no attribute for
           them: "default" makes reader.LevelsInFile and reader.FileRate
           exist. -->
      <IntVectorProperty name="NumberOfLevels"
                         label="Levels In File"
                         command="GetNumberOfLevels"
                         information_only="1"
                         panel_visibility="default">
        <SimpleIntInformationHelper />
        <Documentation>The temporal decomposition levels the file holds.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="FileRate"
                            label="File Rate"
                            command="GetFileRate"
                            information_only="1"
                            panel_visibility="default">
        <SimpleDoubleInformationHelper />
        <Documentation>The file's size in bits per vertex per frame (all its bytes).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfStoredFrames"
                         label="Frames In File"
                         command="GetNumberOfStoredFrames"
                         information_only="1"
                         panel_visibility="default">
        <SimpleIntInformationHelper />
        <Documentation>The time steps the file holds (all levels decoded).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfSegments"
                         label="Segments In File"
                         command="GetNumberOfSegments"
                         information_only="1"
                         panel_visibility="default">
        <SimpleIntInformationHelper />
        <Documentation>The time segments the file holds, each decoded on its own (1 for a format 1.x file).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfFilePieces"
                         label="Pieces In File"
                         command="GetNumberOfFilePieces"
                         information_only="1"
                         panel_visibility="default">
        <SimpleIntInformationHelper />
        <Documentation>The spatial pieces the file holds (twc encode --pieces, or a write from several ranks); each rank of a parallel session decodes its share of them.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfDecodes"
                         command="GetNumberOfDecodes"
                         information_only="1"
                         panel_visibility="never">
        <SimpleIntInformationHelper />
        <Documentation>How many time segments the reader decoded so far (a file of one segment: once per Detail Levels value).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads"
                         label="Number of Threads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>
          Threads the codec runs on. 0, the default, takes every core: on
          ParaView's SMP backend, or on STDThread where that is the
          Sequential one (Debian's ParaView starts on it, which would leave
          the codec on one core). 1 runs on ParaView's own thread only; N on
          at most N. The result is the same, byte for byte, for any number.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="twc"
                       file_description="TWC Compressed Animated Mesh" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <!-- ================================================================== -->
  <ProxyGroup name="writers">
    <WriterProxy name="TWCWriter" class="vtkTWCWriter" label="TWC Writer" supports_parallel="1">
      <Documentation short_help="Write every time step into one .twc file.">
        Compresses every time step of an animated mesh (polydata or unstructured
        grid whose points move while its cells stay the same) into one .twc
        file with the temporal wavelet coder. All time steps are read, whatever
        time is shown. An input of more than one segment (see Segment Length)
        is streamed: the steps are read one at a time, two to four times over,
        and coded a segment at a time, so that memory stays that of a few
        segments. The
        file is written under a temporary name and renamed, so that a failure
        never leaves a half-written file. Point and cell data arrays are
        stored exactly (see Data Arrays).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" panel_visibility="never">
        <!-- The input domain of the writer and the three filters (the same in
             each): what their classes accept, any vtkPointSet (polydata,
             unstructured and structured grids).
             Composite datasets of point sets (Exodus, IOSS, glTF, Group
             Datasets) stay in it on purpose (composite_data_supported="1", as
             ParaView's default): the GUI still offers the filters and Save Data
             for them, and the classes refuse them with a sentence that says to
             apply Merge Blocks first. Left out, the menu item would only be
             greyed out with "Input must be vtkPointSet", which says nothing to
             someone whose Exodus blocks are unstructured grids. (Issue 9 codes
             each block; then the domain stays as it is.)
             Image data, rectilinear grids, tables and other types are out of
             it: the GUI greys the filters out and does not offer .twc in Save
             Data, and pvpython's SaveData says "No matching writer found for
             extension: twc". From Python or C++ the classes refuse them with
             a sentence too. -->
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <Documentation>The animated mesh to write.</Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            panel_visibility="never">
        <Documentation>The .twc file to write.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="TargetMode"
                         label="Target"
                         command="SetTargetMode"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <!-- The texts are the values in Python (Target="Rate"): short. -->
          <Entry value="1" text="Rate" />
          <Entry value="2" text="KG error" />
          <Entry value="3" text="Maximum error" />
          <Entry value="0" text="Quantization step" />
        </EnumerationDomain>
        <Documentation>
          What the compression aims at: a rate in bits per vertex per frame
          (every byte of the file counted), a KG error in percent, a largest
          error of any coordinate (guaranteed), or a quantization step.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Rate"
                            command="SetRate"
                            number_of_elements="1"
                            default_values="2">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Target rate in bits per vertex per frame.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="KGError"
                            label="KG Error (%)"
                            command="SetKGError"
                            number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Target KG error in percent (Karni and Gotsman).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaxError"
                            label="Maximum Error"
                            command="SetMaxError"
                            number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Largest error of any decoded coordinate, in the units of the points.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Step"
                            label="Quantization Step"
                            command="SetStep"
                            number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Every subband is quantized as finely as a uniform grid of this step on
          the coordinates would be (units of the points).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="0" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Arrays"
                         label="Data Arrays"
                         command="SetArrays"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="2" text="All" />
          <Entry value="1" text="Static only" />
          <Entry value="0" text="None" />
        </EnumerationDomain>
        <Documentation>
          The point and cell data arrays stored with the geometry, exactly: all
          of them, only those that do not change over time, or none. Their
          bytes count in the rate.
        </Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="DefaultFieldBound"
                            label="Field Bound"
                            command="SetDefaultFieldBound"
                            number_of_elements="1"
                            default_values="lossless">
        <Documentation>
          How the time-varying float arrays are kept: "lossless" (exactly, the
          default), "rel:1e-3" (every decoded value within 1e-3 times its
          component's range over all time steps, as zfp and SZ3 users set
          bounds), "abs:0.01" (within 0.01), or "drop". Integer and static
          arrays stay exact. Arrays named in Field Bounds per Array take theirs.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FieldBounds"
                            label="Field Bounds per Array"
                            command="SetFieldBound"
                            clean_command="ClearFieldBounds"
                            repeat_command="1"
                            number_of_elements_per_command="2"
                            number_of_elements="0">
        <Documentation>
          Pairs of an array name and its bound (as Field Bound), e.g. "U",
          "rel:1e-3", "p", "abs:0.5": the arrays named here take their own.
        </Documentation>
        <Hints>
          <AllowRestoreDefaults />
        </Hints>
      </StringVectorProperty>
      <IntVectorProperty name="Wavelet"
                         command="SetWavelet"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="[2,0]" />
          <Entry value="1" text="[2,2]" />
          <Entry value="2" text="[4,2]" />
          <Entry value="3" text="[6,2]" />
        </EnumerationDomain>
        <Documentation>
          The lifting scheme (predict taps, update taps); [4,2] is the paper's best.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="BandCoder"
                         command="SetBandCoder"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Grouped (format 5.0)" />
          <Entry value="1" text="Binary (formats 1.0-3.0)" />
        </EnumerationDomain>
        <Documentation>
          The entropy coder of the geometry. Grouped (the default) decodes about 1.7 times
          faster at the same size; Binary writes the files of formats 1.0-3.0, which earlier
          TWC releases read.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Levels"
                         command="SetLevels"
                         number_of_elements="1"
                         default_values="-1">
        <!-- An enumeration rather than a range, so that the GUI says
             "Default" and "Auto" and not -1 and -2; in Python the value is
             the text: "Default", "Auto" or "1".."24" (an integer works too). -->
        <EnumerationDomain name="enum">
          <Entry value="-1" text="Default" />
          <Entry value="-2" text="Auto" />
          <Entry value="1" text="1" />
          <Entry value="2" text="2" />
          <Entry value="3" text="3" />
          <Entry value="4" text="4" />
          <Entry value="5" text="5" />
          <Entry value="6" text="6" />
          <Entry value="7" text="7" />
          <Entry value="8" text="8" />
          <Entry value="9" text="9" />
          <Entry value="10" text="10" />
          <Entry value="11" text="11" />
          <Entry value="12" text="12" />
          <Entry value="13" text="13" />
          <Entry value="14" text="14" />
          <Entry value="15" text="15" />
          <Entry value="16" text="16" />
          <Entry value="17" text="17" />
          <Entry value="18" text="18" />
          <Entry value="19" text="19" />
          <Entry value="20" text="20" />
          <Entry value="21" text="21" />
          <Entry value="22" text="22" />
          <Entry value="23" text="23" />
          <Entry value="24" text="24" />
        </EnumerationDomain>
        <Documentation>
          Temporal decomposition levels. Default: 4 (7 from 1024 time steps);
          Auto: the codec's rate-distortion models choose them for the target
          (twc encode --levels auto); or 1 to 24, never more than log2 of the
          number of time steps.
        </Documentation>
      </IntVectorProperty>
      <!-- The default is the codec's twc::DefaultSegmentFrames (64 where it
           is 0), as vtkTWCWriter's constructor sets it; test_plugin_xml.py
           checks that the two agree. -->
      <IntVectorProperty name="SegmentLength"
                         label="Segment Length"
                         command="SetSegmentLength"
                         number_of_elements="1"
                         default_values="128"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" />
        <Documentation>
          Time steps per time segment. An input of more than one segment
          (more than 1.5 times this many steps: a shorter remainder joins the
          last segment) is streamed:
          read one step at a time, two to four times over (a first reading for
          a rate or KG error target or when there are data arrays, the coding,
          a last reading to measure the errors), and written as segments of
          this many steps, each decodable on its own, so that the writer holds
          a few segments and the TWC reader decodes only the segment it shows. 0 gathers every step in memory and codes them as
          one segment (a format 1.0 file). Longer segments cost fewer bytes at
          the same error and more memory; a segment needs at least 2^Levels
          steps.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Streaming"
                         label="Streaming"
                         command="SetStreaming"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic" />
          <Entry value="1" text="Always" />
          <Entry value="2" text="Never" />
        </EnumerationDomain>
        <Documentation>
          Whether an input of more than one segment is streamed (read a step
          at a time, with memory for a few segments) or gathered in memory and
          coded at once. Gathering meets the target by a search over the whole
          file and gives the better file (streamed: a KG error 2-8 % higher at
          the same rate); streaming is for inputs that do not fit. Automatic
          streams when every step's coordinates would take more than a fifth
          of the memory the codec may use (TWC_MAX_MEMORY, else half of the
          memory available), as twc encode does.
        </Documentation>
      </IntVectorProperty>
      <!-- What the last write reached (pvpython: writer.UpdatePropertyInformation(),
           then writer.GetPropertyValue("FileBytes") and so on; SaveData drops
           its writer, so use CreateWriter and UpdatePipeline to read them).
           Hidden: the Save Data dialog is shown before writing. -->
      <IdTypeVectorProperty name="FileBytes"
                            command="GetFileBytes"
                            information_only="1"
                            panel_visibility="never">
        <SimpleIdTypeInformationHelper />
        <Documentation>The size of the file written last, in bytes.</Documentation>
      </IdTypeVectorProperty>
      <DoubleVectorProperty name="BitsPerVertexPerFrame"
                            command="GetBitsPerVertexPerFrame"
                            information_only="1"
                            panel_visibility="never">
        <SimpleDoubleInformationHelper />
        <Documentation>The rate of the file written last: 8 bytes / (points x time steps).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="WrittenKGError"
                            command="GetWrittenKGError"
                            information_only="1"
                            panel_visibility="never">
        <SimpleDoubleInformationHelper />
        <Documentation>The KG error (%) of the file written last, decoded, against the input.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="WrittenMaxError"
                            command="GetWrittenMaxError"
                            information_only="1"
                            panel_visibility="never">
        <SimpleDoubleInformationHelper />
        <Documentation>The largest coordinate error of the file written last, decoded, against the input.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="WrittenSegments"
                         command="GetWrittenSegments"
                         information_only="1"
                         panel_visibility="never">
        <SimpleIntInformationHelper />
        <Documentation>The time segments of the file written last (1 when its steps were gathered in memory).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="WrittenPieces"
                         command="GetWrittenPieces"
                         information_only="1"
                         panel_visibility="never">
        <SimpleIntInformationHelper />
        <Documentation>The spatial pieces of the file written last: one from each rank that held points in a parallel session, else 1.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="InputPasses"
                         command="GetInputPasses"
                         information_only="1"
                         panel_visibility="never">
        <SimpleIntInformationHelper />
        <Documentation>How many times the last write read every time step of its input (1 when gathered in memory).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads"
                         label="Number of Threads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>
          Threads the codec runs on. 0, the default, takes every core: on
          ParaView's SMP backend, or on STDThread where that is the
          Sequential one (Debian's ParaView starts on it, which would leave
          the codec on one core). 1 runs on ParaView's own thread only; N on
          at most N. The result is the same, byte for byte, for any number.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <Property name="Input" show="0" />
        <Property name="FileName" show="0" />
        <WriterFactory extensions="twc"
                       file_description="TWC Compressed Animated Mesh" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>

  <!-- ================================================================== -->
  <ProxyGroup name="filters">
    <SourceProxy name="TemporalWaveletTransform"
                 class="vtkTemporalWaveletFilter"
                 label="Temporal Wavelet Transform">
      <Documentation short_help="Temporal lifting wavelet transform of an animated mesh (forward or inverse)."
                     long_help="Temporal lifting wavelet transform of an animated mesh: point trajectories to wavelet coefficients (Forward) or back (Inverse).">
        The temporal wavelet transform of Payan and Antonini (2007): each
        point's trajectory is lifted along time. Forward: at each input time
        step the output holds the coefficient frame that stands for it, as the
        point array "Coefficients" (and "CoefficientMagnitude"), with field data
        naming its subband ("TWCBand": 0 is the approximation, then details
        coarse to fine), level ("TWCLevel") and kind ("TWCKind"). Inverse: the
        coefficients (possibly quantized) back to point positions at the same
        time values. The filter reads every time step of its input.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <!-- As the writer's input domain: see the comment there. -->
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <Documentation>
          An animated mesh (Forward), or the coefficients of one (Inverse).
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="Direction"
                         command="SetDirection"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Forward" />
          <Entry value="1" text="Inverse" />
        </EnumerationDomain>
        <Documentation>
          Forward: positions to coefficients. Inverse: coefficients to positions
          (the wavelet and levels are read from the input).
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Wavelet"
                         command="SetWavelet"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="[2,0]" />
          <Entry value="1" text="[2,2]" />
          <Entry value="2" text="[4,2]" />
          <Entry value="3" text="[6,2]" />
        </EnumerationDomain>
        <Documentation>
          The lifting scheme of the forward transform; [4,2] is the paper's best.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Direction" value="0" />
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="Levels"
                         command="SetLevels"
                         number_of_elements="1"
                         default_values="-1">
        <EnumerationDomain name="enum">
          <Entry value="-1" text="Default" />
          <Entry value="1" text="1" />
          <Entry value="2" text="2" />
          <Entry value="3" text="3" />
          <Entry value="4" text="4" />
          <Entry value="5" text="5" />
          <Entry value="6" text="6" />
          <Entry value="7" text="7" />
          <Entry value="8" text="8" />
          <Entry value="9" text="9" />
          <Entry value="10" text="10" />
          <Entry value="11" text="11" />
          <Entry value="12" text="12" />
          <Entry value="13" text="13" />
          <Entry value="14" text="14" />
          <Entry value="15" text="15" />
          <Entry value="16" text="16" />
          <Entry value="17" text="17" />
          <Entry value="18" text="18" />
          <Entry value="19" text="19" />
          <Entry value="20" text="20" />
          <Entry value="21" text="21" />
          <Entry value="22" text="22" />
          <Entry value="23" text="23" />
          <Entry value="24" text="24" />
        </EnumerationDomain>
        <Documentation>
          Decomposition levels of the forward transform. Default: 4 (7 from
          1024 time steps); or 1 to 24, never more than log2 of the number of
          time steps.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Direction" value="0" />
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads"
                         label="Number of Threads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>
          Threads the codec runs on. 0, the default, takes every core: on
          ParaView's SMP backend, or on STDThread where that is the
          Sequential one (Debian's ParaView starts on it, which would leave
          the codec on one core). 1 runs on ParaView's own thread only; N on
          at most N. The result is the same, byte for byte, for any number.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Temporal Wavelet" />
        <WarnOnCreate title="Potentially slow operation">
          **Temporal Wavelet Transform** reads every time step of its input,
          which can take a long time for long sequences.
          Do you want to continue?
        </WarnOnCreate>
      </Hints>
    </SourceProxy>
    <!-- ================================================================ -->
    <SourceProxy name="TemporalWaveletQuantizer"
                 class="vtkTemporalWaveletQuantizer"
                 label="Temporal Wavelet Quantizer">
      <Documentation short_help="Quantize temporal wavelet coefficients for a rate or error target, as the .twc encoder would."
                     long_help="Chooses the quantization steps of the wavelet subbands for a target rate, KG error, maximum error or step with the codec's own allocation, and outputs the dequantized coefficients.">
        Takes the output of Temporal Wavelet Transform (Forward), chooses the
        quantization steps of its subbands for the target exactly as the .twc
        encoder does (the codec's bit allocation and rate control), and outputs
        the coefficients quantized and dequantized with them. Apply Temporal
        Wavelet Transform (Inverse) to see the lossy sequence a .twc file with
        these settings would decode to, before writing any file. Field data:
        "TWCSteps" (per band and coordinate), "TWCSubbandBytes" and
        "TWCSubbandRate" (bits per vertex per frame of each band), "TWCRate"
        (the whole file), "TWCPredictedKGError" (from the coefficient errors
        and the synthesis gains), "TWCKGError" and "TWCMaxError" (exact). The
        filter reads every time step of its input.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <!-- As the writer's input domain: see the comment there. -->
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <Documentation>
          The wavelet coefficients (output of Temporal Wavelet Transform, Forward).
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="TargetMode"
                         label="Target"
                         command="SetTargetMode"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <!-- The texts are the values in Python (Target="Rate"): short. -->
          <Entry value="1" text="Rate" />
          <Entry value="2" text="KG error" />
          <Entry value="3" text="Maximum error" />
          <Entry value="0" text="Quantization step" />
        </EnumerationDomain>
        <Documentation>
          What the quantization aims at: the rate of the file (every byte
          counted), a KG error in percent, a largest error of any coordinate,
          or a quantization step.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Rate"
                            command="SetRate"
                            number_of_elements="1"
                            default_values="2">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Target rate in bits per vertex per frame.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="KGError"
                            label="KG Error (%)"
                            command="SetKGError"
                            number_of_elements="1"
                            default_values="1">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Target KG error in percent.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaxError"
                            label="Maximum Error"
                            command="SetMaxError"
                            number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Largest error of any coordinate, in the units of the points.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="3" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Step"
                            label="Quantization Step"
                            command="SetStep"
                            number_of_elements="1"
                            default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Every subband quantized as finely as a uniform grid of this step on
          the coordinates would be.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TargetMode" value="0" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Arrays"
                         label="Data Arrays"
                         command="SetArrays"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="2" text="All" />
          <Entry value="1" text="Static only" />
          <Entry value="0" text="None" />
        </EnumerationDomain>
        <Documentation>
          The point and cell data arrays stored with the geometry, exactly: all
          of them, only those that do not change over time, or none. Their
          bytes count in the rate the steps are chosen for.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads"
                         label="Number of Threads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>
          Threads the codec runs on. 0, the default, takes every core: on
          ParaView's SMP backend, or on STDThread where that is the
          Sequential one (Debian's ParaView starts on it, which would leave
          the codec on one core). 1 runs on ParaView's own thread only; N on
          at most N. The result is the same, byte for byte, for any number.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="Temporal Wavelet" />
        <WarnOnCreate title="Potentially slow operation">
          **Temporal Wavelet Quantizer** reads every time step of its input
          and encodes the whole sequence to choose its steps, which can take
          a long time for long sequences. Do you want to continue?
        </WarnOnCreate>
      </Hints>
    </SourceProxy>

    <!-- ================================================================ -->
    <SourceProxy name="TemporalError"
                 class="vtkTemporalErrorFilter"
                 label="Temporal Error">
      <Documentation short_help="Per-point error of an animated mesh against a reference, and its KG error."
                     long_help="Adds the error vector and its magnitude at every point and time step against a reference sequence, and the KG error over all steps as field data.">
        Compares an animated mesh (Input: a decoded .twc file, or the output of
        Forward, Quantizer, Inverse) with a reference with the same points
        (Reference: the original), at every time step of the input. Adds the
        point arrays "Error" (input minus reference) and "ErrorMagnitude" (the
        active scalars, to colour by), and field data "KGError" (percent, over
        all time steps, as the paper and 'twc compare' measure it), "RMSE",
        "MaxError", "MaxErrorRelative" (to the bounding-box diagonal),
        "FrameRMSE" and "FrameMaxErrorMagnitude". Reads every time step of
        both inputs.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <!-- As the writer's input domain: see the comment there. -->
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <Documentation>The sequence to judge (e.g. the decoded one).</Documentation>
      </InputProperty>
      <InputProperty name="Reference" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <!-- As the writer's input domain: see the comment there. -->
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkPointSet" />
        </DataTypeDomain>
        <Documentation>
          The reference sequence (the original), with the same points in the same order.
        </Documentation>
      </InputProperty>
      <Hints>
        <ShowInMenu category="Temporal Wavelet" />
        <WarnOnCreate title="Potentially slow operation">
          **Temporal Error** reads every time step of both its inputs, which
          can take a long time for long sequences. Do you want to continue?
        </WarnOnCreate>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
