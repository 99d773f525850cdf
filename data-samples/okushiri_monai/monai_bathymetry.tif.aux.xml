<PAMDataset>
  <PAMRasterBand band="1">
    <Metadata>
      <MDI key="STATISTICS_MAXIMUM">0.125</MDI>
      <MDI key="STATISTICS_MEAN">-0.048295736370725</MDI>
      <MDI key="STATISTICS_MINIMUM">-0.13535000383854</MDI>
      <MDI key="STATISTICS_STDDEV">0.05746097939603</MDI>
      <MDI key="STATISTICS_VALID_PERCENT">100</MDI>
    </Metadata>
  </PAMRasterBand>
</PAMDataset>
