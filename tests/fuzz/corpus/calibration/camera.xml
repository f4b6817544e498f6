<?xml version="1.0"?>
<opencv_storage>
<image_width>32</image_width>
<image_height>24</image_height>
<K type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt>
  <data>40. 0. 15.5 0. 40. 11.5 0. 0. 1.</data></K>
<D type_id="opencv-matrix"><rows>1</rows><cols>5</cols><dt>d</dt>
  <data>0. 0. 0. 0. 0.</data></D>
</opencv_storage>
